// The partially saturated method (PSM) of Noble & Torczynski (Int. J. Mod. Phys. C 9:1189, 1998),
// seed Eqs. 3.11-3.13, as a CollisionModel on top of any fluid collision (mrfluid::bgk, mrfluid::trt).
//
// At a node whose cell is covered by particles p (fractions gamma_p, total gamma = min(1, sum),
// see coupling/solid_fraction.hpp), with B = B(gamma, tau) and each particle's share
// B_p = B gamma_p / sum_p gamma_p:
//
//   f_i* = f_i + (1 - B) C_i(f) + sum_p B_p Omega_i^p
//
// where C_i(f) is the fluid collision's change of f_i with its forcing (BGK: -(1/tau)(f_i -
// f_i^eq(rho, u)) + (1 - 1/(2 tau)) S_i, S_i the Guo source of lbm/forcing.hpp: seed Eq. 3.11 plus
// the forcing weighted like the fluid collision, as in waLBerla's PSM sweep; TRT: lbm/trt.hpp), and
// the particle p receives from this node the force
//
//   F_p = - sum_i B_p Omega_i^p c_i            (lattice units; per unit depth in 2D)
//
// the momentum the solid term removed from the fluid (seed Eq. 3.13 before its factor 2R c h; the
// seed prints it with the opposite sign). Mass: sum_i Omega_i = 0 for every operator below, and
// the fluid collision conserves mass, so PSM conserves mass exactly; the fluid's momentum change
// plus sum_p F_p equals the body force the fluid share receives, (1 - B) F, so fluid + particles
// conserve momentum to round-off.
//
// Body force and the solid operator. u = (sum f c + F/2)/rho is the Guo velocity of a node that
// receives the whole force F; a covered node's fluid share receives (1 - B) F, so the velocity the
// solid operators see is u_B = (sum f c + (1 - B) F/2)/rho = u - B F/(2 rho). With u instead (as
// before), a fully covered node (B = 1) left the seed's operator with the momentum rho u_s + F/2
// rather than rho u_s: a flow of F/2 per step and node through the solid (visible at Phi >= 0.4,
// tests/validation/psm/test_psm_leak.cpp). The fluid part keeps u (its forcing is the fluid
// collision's own). Without a body force u_B = u and nothing changes.
//
// With TRT (psm<trt>) B(gamma, tau) and the Holdych operator's 1/tau take tau = tau+ (the fluid's
// tau, which sets the viscosity); the fluid share relaxes with both TRT rates.
//
// Three compile-time choices, each a named type:
//   fluid collision:          bgk (default), trt, or any CollisionModel (lbm/bgk.hpp, lbm/trt.hpp)
//   weighting B(gamma, tau):  psm_weighting::noble_torczynski  gamma (tau - 1/2) / ((1 - gamma) +
//                             (tau - 1/2))  (seed Eq. 3.12)
//                             psm_weighting::solid_fraction    gamma
//   solid operator Omega_i (i-bar the opposite direction, u_s = V + omega x (x - X) of the particle):
//     psm_solid::noble_torczynski  f_ibar - f_ibar^eq(rho, u_B) + f_i^eq(rho, u_s) - f_i  (seed Eq. 3.12)
//     psm_solid::holdych           f_i^eq(rho, u_s) - f_i + (1 - 1/tau)(f_i - f_i^eq(rho, u_B))
//     psm_solid::superposition     f_ibar - f_ibar^eq(rho, u_s) + f_i^eq(rho, u_s) - f_i
// The default is BGK with the seed's pair. Which pair is most accurate at coarse resolution is
// measured in tests/validation/psm and reported in docs/coupling.md: at the seed's R = 3 lattice
// units the seed's pair is 4-11 % low on the Sangani-Acrivos drag (tau = 0.75), while
// psm<bgk, psm_weighting::noble_torczynski, psm_solid::superposition> is within 1 % (also in 3D):
// use it at low resolution. With BGK every pair degrades as tau grows (-42 % at tau = 5, R = 8);
// psm<trt, psm_weighting::noble_torczynski, psm_solid::superposition> stays within 1 % up to tau = 5
// (docs/coupling.md): use it for large tau.
//
// The particles reach the policy through the node field (concepts/collision.hpp): lattice_fluid::
// step(coverage) with a solid_coverage (coupling/solid_fraction.hpp) hands each node's cell view
// (its covering particles) to collide() in ctx.cell; this header does not include coupling/. In a
// plain step() (no field) psm is its fluid collision everywhere.
//
// Cost: psm declares the covered-runs hook of the CollisionModel contract (plain_collision = the
// fluid collision), so lattice_fluid runs the nodes outside the coverage's runs through the inlined,
// vectorised fluid loop and only the covered ones (~15 % of the lattice at 10 % solid area, R = 3)
// through collide(); an empty map runs at the fluid collision's rate (docs/performance.md). The
// nodes covered by one particle (nearly all of them) come as run cells (their fraction and velocity
// stored by run, concepts/collision.hpp): that path has no branch, so the loop over such a run
// vectorises like the plain one, with the same operations as the general path bit for bit.
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstddef>
#include <span>
#include <type_traits>
#include <utility>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/lattice/unroll.hpp"
#include "mrfluid/lbm/bgk.hpp"
#include "mrfluid/lbm/equilibrium.hpp"
#include "mrfluid/lbm/forcing.hpp"

namespace mrfluid {

namespace psm_weighting {

/// B = gamma (tau - 1/2) / ((1 - gamma) + (tau - 1/2)) (Noble & Torczynski 1998; seed Eq. 3.12).
struct noble_torczynski {
  static constexpr const char* name = "noble_torczynski";
  template <class Real>
  [[nodiscard]] static MRFLUID_ALWAYS_INLINE Real weight(Real gamma, Real tau) noexcept {
    const Real t = tau - Real(0.5);
    return gamma * t / ((Real(1) - gamma) + t);
  }
};

/// B = gamma, the solid fraction itself.
struct solid_fraction {
  static constexpr const char* name = "solid_fraction";
  template <class Real>
  [[nodiscard]] static MRFLUID_ALWAYS_INLINE Real weight(Real gamma, Real /*tau*/) noexcept {
    return gamma;
  }
};

}  // namespace psm_weighting

namespace psm_solid {

/// Omega_i = f_ibar - f_ibar^eq(rho, u) + f_i^eq(rho, u_s) - f_i (Noble & Torczynski; seed Eq. 3.12).
struct noble_torczynski {
  static constexpr const char* name = "noble_torczynski";
  template <Lattice L, std::size_t I, class Real, class P>
  [[nodiscard]] static MRFLUID_ALWAYS_INLINE Real term(const P& f, const P& feq, const P& feq_solid,
                                                       Real /*omega*/) noexcept {
    constexpr auto o = static_cast<std::size_t>(L::opposite[I]);
    return f[o] - feq[o] + feq_solid[I] - f[I];
  }
};

/// Omega_i = f_i^eq(rho, u_s) - f_i + (1 - 1/tau)(f_i - f_i^eq(rho, u)) (Holdych et al. 1998 type).
struct holdych {
  static constexpr const char* name = "holdych";
  template <Lattice L, std::size_t I, class Real, class P>
  [[nodiscard]] static MRFLUID_ALWAYS_INLINE Real term(const P& f, const P& feq, const P& feq_solid,
                                                       Real omega) noexcept {
    return feq_solid[I] - f[I] + (Real(1) - omega) * (f[I] - feq[I]);
  }
};

/// Omega_i = f_ibar - f_ibar^eq(rho, u_s) + f_i^eq(rho, u_s) - f_i (superposition form).
struct superposition {
  static constexpr const char* name = "superposition";
  template <Lattice L, std::size_t I, class Real, class P>
  [[nodiscard]] static MRFLUID_ALWAYS_INLINE Real term(const P& f, const P& /*feq*/, const P& feq_solid,
                                                       Real /*omega*/) noexcept {
    constexpr auto o = static_cast<std::size_t>(L::opposite[I]);
    return f[o] - feq_solid[o] + feq_solid[I] - f[I];
  }
};

}  // namespace psm_solid

/// A weighting: a named type with a static weight(gamma, tau).
template <class W>
concept PsmWeighting = requires(double g, double t) {
  { W::name } -> std::convertible_to<const char*>;
  { W::weight(g, t) } -> std::same_as<double>;
};

/// A solid operator: a named type with a static term<L, I>(f, feq, feq_solid, omega).
template <class S>
concept PsmSolidOperator = requires(const population_array<D2Q9, double>& f) {
  { S::name } -> std::convertible_to<const char*>;
  { S::template term<D2Q9, 1, double>(f, f, f, 1.0) } -> std::same_as<double>;
};

/// The cell data psm reads from ctx.cell (coupling/solid_fraction.hpp's solid_coverage::cell_view):
/// the node's first entry (head, none for a fluid node) into an array of entries linked by next,
/// each with the particle's fraction gamma of the cell, its velocity at the node (indexable by
/// std::ptrdiff_t) and the force the node exerts on it (written by psm).
template <class C>
concept PsmCell = requires(const C& c) {
  { C::dimension } -> std::convertible_to<int>;
  { C::none } -> std::convertible_to<typename C::index>;
  { c.head } -> std::convertible_to<typename C::index>;
  c.entries[0].gamma;
  c.entries[0].velocity[std::ptrdiff_t(0)];
  c.entries[0].force[std::ptrdiff_t(0)];
  { c.entries[0].next } -> std::convertible_to<typename C::index>;
};

/// A run cell (coupling/solid_fraction.hpp's solid_coverage::run_cell_view, concepts/collision.hpp):
/// a node covered by one particle, whose fraction gamma[slot] (in (0, 1]) and velocity
/// velocity[a][slot] psm reads and whose force it writes to force[a][slot].
template <class C>
concept PsmRunCell = requires(const C& c) {
  { C::dimension } -> std::convertible_to<int>;
  c.gamma[c.slot];
  c.velocity[0][c.slot];
  c.force[0][c.slot] = c.gamma[c.slot];
};

/// The PSM collision policy. It reads the node's covering particles (their fractions and solid
/// velocities) from the collision context's cell and writes, for each covered node, the force on
/// each covering particle into the cell's entries (solid_coverage::entry::force);
/// coupling/hydrodynamic_force.hpp sums them per particle. At a node no particle covers, and in a
/// step without a node field, it is exactly its fluid collision.
template <class FluidCollision = bgk, PsmWeighting Weighting = psm_weighting::noble_torczynski,
          PsmSolidOperator SolidOperator = psm_solid::noble_torczynski>
class psm {
 public:
  using fluid_collision = FluidCollision;
  using weighting = Weighting;
  using solid_operator = SolidOperator;
  /// What collide() does at a node no particle covers (the covered-runs hook, concepts/collision.hpp).
  using plain_collision = FluidCollision;

  psm() = default;
  explicit psm(FluidCollision fluid) noexcept(std::is_nothrow_move_constructible_v<FluidCollision>)
      : fluid_(std::move(fluid)) {}

  [[nodiscard]] const FluidCollision& plain() const noexcept { return fluid_; }
  /// The prepare hook (concepts/collision.hpp), forwarded to the fluid collision.
  template <class Real>
  void prepare(Real omega) noexcept {
    if constexpr (requires { fluid_.prepare(omega); }) fluid_.prepare(omega);
  }
  [[nodiscard]] const FluidCollision& fluid() const noexcept { return fluid_; }

  /// The fluid collision's viscosity (the solid term does not change it).
  template <class Real>
  [[nodiscard]] Real viscosity(Real tau) const noexcept {
    return fluid_.viscosity(tau);
  }

  template <Lattice L, class R, class Cell>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, R, Cell>& ctx,
                                     population_array<L, R>& f) const noexcept {
    collide_node<true>(ctx, f);
  }
  /// The unforced entry (ctx.force == 0): plain nodes take the fluid collision's unforced entry, the
  /// same arithmetic as lattice_fluid's plain path (adding the vanishing force terms would change no
  /// bit).
  template <Lattice L, class R, class Cell>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, R, Cell>& ctx, population_array<L, R>& f,
                                     std::false_type) const noexcept {
    collide_node<false>(ctx, f);
  }

 private:
  template <bool Forced, Lattice L, class R, class Cell>
  MRFLUID_ALWAYS_INLINE void collide_node(const collision_context<L, R, Cell>& ctx,
                                          population_array<L, R>& f) const noexcept {
    if constexpr (std::is_same_v<Cell, no_cell>) {
      fluid_collide<Forced>(ctx, f);
    } else if constexpr (PsmRunCell<Cell>) {
      static_assert(Cell::dimension == L::d && std::is_same_v<typename Cell::real, R>,
                    "mrfluid::psm: the run cell's dimension and Real must match the lattice and solver");
      constexpr auto d = static_cast<std::size_t>(L::d);
      const std::size_t s = ctx.cell.slot;
      std::array<R, d> us;
      for (std::size_t a = 0; a < d; ++a) us[a] = ctx.cell.velocity[a][s];
      const auto force = solid_collide_one<Forced, true>(ctx, f, ctx.cell.gamma[s], us);
      for (std::size_t a = 0; a < d; ++a) ctx.cell.force[a][s] = force[a];
    } else {
      static_assert(PsmCell<Cell>, "mrfluid::psm: the node field's cells are not PSM cells (solid_coverage)");
      static_assert(Cell::dimension == L::d,
                    "mrfluid::psm: the coverage's dimension must match the lattice dimension");
      static_assert(std::is_same_v<typename Cell::real, R>,
                    "mrfluid::psm: the solver's float type must match the coverage's Real");
      if (ctx.cell.head == Cell::none) [[likely]] {
        fluid_collide<Forced>(ctx, f);
        return;
      }
      solid_collide<Forced>(ctx, f);
    }
  }

  /// The fluid collision with a context without cell (it need not know the field's cells).
  template <bool Forced, Lattice L, class R, class Cell>
  MRFLUID_ALWAYS_INLINE void fluid_collide(const collision_context<L, R, Cell>& ctx,
                                           population_array<L, R>& f) const noexcept {
    const collision_context<L, R> plain{ctx.node, ctx.rho, ctx.u, ctx.force, ctx.omega, {}};
    if constexpr (!Forced && requires { fluid_.collide(plain, f, std::false_type{}); }) {
      fluid_.collide(plain, f, std::false_type{});
    } else {
      fluid_.collide(plain, f);
    }
  }

  // Forced = false: ctx.force == 0 and the vanishing Guo source terms are dropped (they would add
  // +-0 to nonzero populations, which changes no bit).
  //
  // Nearly every covered node has one covering particle: that case is inlined into the sweep with
  // the node's arrays in registers; the general case (a shared cell) stays out of line. Both do the
  // same operations in the same order, so they agree bit for bit.
  template <bool Forced, Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE void solid_collide(const collision_context<L, Real, Cell>& ctx,
                                           population_array<L, Real>& f) const noexcept {
    auto& first = ctx.cell.entries[static_cast<std::size_t>(ctx.cell.head)];
    if (first.next == Cell::none) [[likely]] {
      const auto force = solid_collide_one<Forced, false>(ctx, f, first.gamma, velocity_of<L, Real>(first));
      for (std::size_t a = 0; a < force.size(); ++a) first.force[static_cast<std::ptrdiff_t>(a)] = force[a];
    } else {
      solid_collide_shared<Forced>(ctx, f);
    }
  }

  /// One covering particle (fraction g, velocity us at the node): its force is returned. Run:
  /// g is known to be in (0, 1] (a run cell), so min(g, 1) = g and g > 0, and dropping both tests
  /// changes no bit; without them the loop over a uniform run vectorises.
  template <bool Forced, bool Run, Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE std::array<Real, static_cast<std::size_t>(L::d)> solid_collide_one(
      const collision_context<L, Real, Cell>& ctx, population_array<L, Real>& f, Real g,
      const std::array<Real, static_cast<std::size_t>(L::d)>& us) const noexcept {
    const Real gsum = Real(0) + g;
    Real b, share;
    if constexpr (Run) {
      b = Weighting::weight(gsum, Real(1) / ctx.omega);
      share = b / gsum;
    } else {
      b = Weighting::weight(std::min(gsum, Real(1)), Real(1) / ctx.omega);
      share = gsum > Real(0) ? b / gsum : Real(0);
    }
    const population_array<L, Real> feq = equilibria<L, Real>(ctx.rho, ctx.u);
    const population_array<L, Real> feq_op = Forced ? solid_view_equilibria(ctx, b) : feq;
    population_array<L, Real> solid{};
    const auto force = add_solid_term(ctx, f, feq_op, us, share * g, solid);
    fluid_share<Forced>(ctx, f, feq, b, solid);
    return force;
  }

  template <bool Forced, Lattice L, class Real, class Cell>
  [[gnu::noinline]] void solid_collide_shared(const collision_context<L, Real, Cell>& ctx,
                                              population_array<L, Real>& f) const noexcept {
    auto* const entries = ctx.cell.entries;
    const auto at = [entries](auto e) -> auto& { return entries[static_cast<std::size_t>(e)]; };
    Real gsum(0);
    for (auto e = ctx.cell.head; e != Cell::none; e = at(e).next) gsum += at(e).gamma;
    const Real b = Weighting::weight(std::min(gsum, Real(1)), Real(1) / ctx.omega);
    const Real share = gsum > Real(0) ? b / gsum : Real(0);
    const population_array<L, Real> feq = equilibria<L, Real>(ctx.rho, ctx.u);
    const population_array<L, Real> feq_op = Forced ? solid_view_equilibria(ctx, b) : feq;
    population_array<L, Real> solid{};
    for (auto e = ctx.cell.head; e != Cell::none; e = at(e).next) {
      const auto force =
          add_solid_term(ctx, f, feq_op, velocity_of<L, Real>(at(e)), share * at(e).gamma, solid);
      for (std::size_t a = 0; a < force.size(); ++a) at(e).force[static_cast<std::ptrdiff_t>(a)] = force[a];
    }
    fluid_share<Forced>(ctx, f, feq, b, solid);
  }

  // The solid operators see u_B = u - B F / (2 rho): only the fluid share (1 - B) of the body
  // force shifts the velocity (see the file comment).
  template <Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE static population_array<L, Real> solid_view_equilibria(
      const collision_context<L, Real, Cell>& ctx, Real b) noexcept {
    std::array<Real, static_cast<std::size_t>(L::d)> ub = ctx.u;
    const Real k = Real(0.5) * b / ctx.rho;
    for (std::size_t a = 0; a < ub.size(); ++a) ub[a] -= k * ctx.force[a];
    return equilibria<L, Real>(ctx.rho, ub);
  }

  template <Lattice L, class Real, class Entry>
  MRFLUID_ALWAYS_INLINE static std::array<Real, static_cast<std::size_t>(L::d)> velocity_of(
      const Entry& en) noexcept {
    std::array<Real, static_cast<std::size_t>(L::d)> us{};
    for (std::size_t a = 0; a < us.size(); ++a) us[a] = en.velocity[static_cast<std::ptrdiff_t>(a)];
    return us;
  }

  /// One covering particle's share bp of the solid term (solid velocity us), added to `solid`; the
  /// force on the particle is returned.
  template <Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE static std::array<Real, static_cast<std::size_t>(L::d)> add_solid_term(
      const collision_context<L, Real, Cell>& ctx, const population_array<L, Real>& f,
      const population_array<L, Real>& feq_op, const std::array<Real, static_cast<std::size_t>(L::d)>& us,
      Real bp, population_array<L, Real>& solid) noexcept {
    constexpr auto q = static_cast<std::size_t>(L::q);
    constexpr auto d = static_cast<std::size_t>(L::d);
    const population_array<L, Real> feq_solid = equilibria<L, Real>(ctx.rho, us);
    std::array<Real, d> force{};
    unroll<q>([&](auto i) {
      const Real v = bp * SolidOperator::template term<L, i>(f, feq_op, feq_solid, ctx.omega);
      solid[i] += v;
      unroll<d>([&](auto a) {
        constexpr int ca = L::c[i][a];
        if constexpr (ca == 1) force[a] -= v;
        if constexpr (ca == -1) force[a] += v;
      });
    });
    return force;
  }

  /// The fluid share: the fluid collision's change of f weighted by 1 - B, plus the solid term.
  template <bool Forced, Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE void fluid_share(const collision_context<L, Real, Cell>& ctx,
                                         population_array<L, Real>& f, const population_array<L, Real>& feq,
                                         Real b, const population_array<L, Real>& solid) const noexcept {
    constexpr auto q = static_cast<std::size_t>(L::q);
    const Real fluid = Real(1) - b;
    population_array<L, Real> relax, source;
    const collision_context<L, Real> plain{ctx.node, ctx.rho, ctx.u, ctx.force, ctx.omega, {}};
    constexpr bool hook = requires {
      fluid_.weighted_collision(plain, f, feq, fluid, relax, source, std::bool_constant<Forced>{});
    };
    if constexpr (hook) {
      fluid_.weighted_collision(plain, f, feq, fluid, relax, source, std::bool_constant<Forced>{});
    } else {
      population_array<L, Real> g = f;
      fluid_collide<Forced>(plain, g);
      unroll<q>([&](auto i) { relax[i] = fluid * (g[i] - f[i]); });
    }
    if constexpr (Forced && hook) {
      unroll<q>([&](auto i) { f[i] += relax[i] + solid[i] + source[i]; });
    } else {
      unroll<q>([&](auto i) { f[i] += relax[i] + solid[i]; });
    }
  }

  [[no_unique_address]] FluidCollision fluid_{};
};

}  // namespace mrfluid
