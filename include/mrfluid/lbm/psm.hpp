// The partially saturated method (PSM) of Noble & Torczynski (Int. J. Mod. Phys. C 9:1189, 1998),
// seed Eqs. 3.11-3.13, as a CollisionModel beside mrfluid::bgk.
//
// At a node whose cell is covered by particles p (fractions gamma_p, total gamma = min(1, sum),
// see coupling/solid_fraction.hpp), with B = B(gamma, tau) and each particle's share
// B_p = B gamma_p / sum_p gamma_p:
//
//   f_i* = f_i - (1 - B) (1/tau) (f_i - f_i^eq(rho, u)) + sum_p B_p Omega_i^p + (1 - B)(1 - 1/(2 tau)) S_i
//
// (seed Eq. 3.11 plus Guo forcing S_i, lbm/forcing.hpp, weighted like the fluid collision, as in
// waLBerla's PSM sweep), and the particle p receives from this node the force
//
//   F_p = - sum_i B_p Omega_i^p c_i            (lattice units; per unit depth in 2D)
//
// the momentum the solid term removed from the fluid (seed Eq. 3.13 before its factor 2R c h; the
// seed prints it with the opposite sign). Mass: sum_i Omega_i = 0 for every operator below, and
// sum_i (f_i - f_i^eq) = 0, so PSM conserves mass exactly; the fluid's momentum change plus
// sum_p F_p equals the body force added, so fluid + particles conserve momentum to round-off.
//
// Two compile-time choices, each a named type:
//   weighting B(gamma, tau):  psm_weighting::noble_torczynski  gamma (tau - 1/2) / ((1 - gamma) + (tau -
//   1/2))  (seed Eq. 3.12)
//                             psm_weighting::solid_fraction    gamma
//   solid operator Omega_i (i-bar the opposite direction, u_s = V + omega x (x - X) of the particle):
//     psm_solid::noble_torczynski  f_ibar - f_ibar^eq(rho, u) + f_i^eq(rho, u_s) - f_i         (seed
//     Eq. 3.12) psm_solid::holdych           f_i^eq(rho, u_s) - f_i + (1 - 1/tau)(f_i - f_i^eq(rho, u))
//     psm_solid::superposition     f_ibar - f_ibar^eq(rho, u_s) + f_i^eq(rho, u_s) - f_i
// The default is the seed's pair. Which pair is most accurate at coarse resolution is measured in
// tests/validation/psm and reported in docs/coupling.md: at the seed's R = 3 lattice units the
// seed's pair is 4-11 % low on the Sangani-Acrivos drag (tau = 0.75), while
// psm<psm_weighting::noble_torczynski, psm_solid::superposition> is within 1 % (also in 3D): use it
// at low resolution, and keep tau <= 1 (every pair degrades as tau grows).
//
// Cost: psm declares the covered-runs hook of the CollisionModel contract (plain_collision = bgk,
// covered_runs from the coverage map's per-row runs), so lattice_fluid runs the uncovered nodes
// through its inlined, vectorised BGK loop and only the covered ones (~15 % of the lattice at 10 %
// solid area, R = 3) through collide(); an empty map runs at the BGK rate (docs/performance.md).
#pragma once

#include <algorithm>
#include <array>
#include <concepts>
#include <cstddef>
#include <span>
#include <type_traits>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/coupling/solid_fraction.hpp"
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

/// The PSM collision policy. It reads the coverage map (which nodes particles cover, their
/// fractions and solid velocities) and writes, for each covered node, the force on each covering
/// particle into the map's entries (solid_coverage::entry::force); coupling/hydrodynamic_force.hpp
/// sums them per particle. At a node no particle covers it is exactly mrfluid::bgk.
///
/// The map is held by pointer and read at every node, so it may be rebuilt between steps (the
/// particles move) without touching the solver's copy of the policy.
template <PsmWeighting Weighting = psm_weighting::noble_torczynski,
          PsmSolidOperator SolidOperator = psm_solid::noble_torczynski, int Dim = 2, class Real = double>
class psm {
 public:
  using weighting = Weighting;
  using solid_operator = SolidOperator;
  using coverage_type = solid_coverage<Dim, Real>;
  /// What collide() does at a node no particle covers (the covered-runs hook, concepts/collision.hpp).
  using plain_collision = bgk;
  static constexpr int dimension = Dim;

  psm() = default;  ///< unbound: every node is fluid (BGK)
  explicit psm(coverage_type& coverage) noexcept : coverage_(&coverage) {}

  void bind(coverage_type& coverage) noexcept { coverage_ = &coverage; }
  [[nodiscard]] coverage_type* coverage() const noexcept { return coverage_; }

  /// The covered nodes of the rows holding nodes first .. first + count - 1, as sorted runs (the
  /// covered-runs hook: every other node is plain BGK). Empty when unbound.
  [[nodiscard]] std::span<const node_run> covered_runs(std::size_t first, std::size_t count) const noexcept {
    if (coverage_ == nullptr) return {};
    return coverage_->runs(first, count);
  }

  template <Lattice L, class R>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, R>& ctx,
                                     population_array<L, R>& f) const noexcept {
    static_assert(L::d == Dim,
                  "mrfluid::psm: the lattice dimension must match the psm's Dim template argument");
    static_assert(std::is_same_v<R, Real>, "mrfluid::psm: the solver's float type must match the psm's Real");
    const auto first = coverage_ != nullptr ? coverage_->head(ctx.node) : coverage_type::none;
    if (first == coverage_type::none) [[likely]] {
      bgk{}.collide(ctx, f);
      return;
    }
    solid_collide<true>(ctx, f, first);
  }
  /// The unforced entry (ctx.force == 0): plain nodes take bgk's unforced entry, the same
  /// arithmetic as lattice_fluid's plain path (adding the vanishing force terms would change no bit).
  template <Lattice L, class R>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, R>& ctx, population_array<L, R>& f,
                                     std::false_type) const noexcept {
    static_assert(L::d == Dim,
                  "mrfluid::psm: the lattice dimension must match the psm's Dim template argument");
    static_assert(std::is_same_v<R, Real>, "mrfluid::psm: the solver's float type must match the psm's Real");
    const auto first = coverage_ != nullptr ? coverage_->head(ctx.node) : coverage_type::none;
    if (first == coverage_type::none) [[likely]] {
      bgk{}.collide(ctx, f, std::false_type{});
      return;
    }
    solid_collide<false>(ctx, f, first);
  }

 private:
  // Forced = false: ctx.force == 0 and the vanishing Guo source terms are dropped (they would add
  // +-0 to nonzero populations, which changes no bit).
  template <bool Forced, Lattice L>
  [[gnu::noinline]] void solid_collide(const collision_context<L, Real>& ctx, population_array<L, Real>& f,
                                       typename coverage_type::index first) const noexcept {
    constexpr auto q = static_cast<std::size_t>(L::q);
    constexpr auto d = static_cast<std::size_t>(L::d);
    auto& entries = coverage_->entries();
    const Real omega = ctx.omega;
    const Real tau = Real(1) / omega;
    Real gsum(0);
    for (auto e = first; e != coverage_type::none; e = entries[static_cast<std::size_t>(e)].next) {
      gsum += entries[static_cast<std::size_t>(e)].gamma;
    }
    const Real gamma = std::min(gsum, Real(1));
    const Real b = Weighting::weight(gamma, tau);
    const Real share = gsum > Real(0) ? b / gsum : Real(0);
    const population_array<L, Real> feq = equilibria<L, Real>(ctx.rho, ctx.u);
    population_array<L, Real> solid{};
    for (auto e = first; e != coverage_type::none; e = entries[static_cast<std::size_t>(e)].next) {
      auto& en = entries[static_cast<std::size_t>(e)];
      const Real bp = share * en.gamma;
      std::array<Real, d> us{};
      for (std::size_t a = 0; a < d; ++a) us[a] = en.velocity[static_cast<Eigen::Index>(a)];
      const population_array<L, Real> feq_solid = equilibria<L, Real>(ctx.rho, us);
      std::array<Real, d> force{};
      unroll<q>([&](auto i) {
        const Real v = bp * SolidOperator::template term<L, i>(f, feq, feq_solid, omega);
        solid[i] += v;
        unroll<d>([&](auto a) {
          constexpr int ca = L::c[i][a];
          if constexpr (ca == 1) force[a] -= v;
          if constexpr (ca == -1) force[a] += v;
        });
      });
      for (std::size_t a = 0; a < d; ++a) en.force[static_cast<Eigen::Index>(a)] = force[a];
    }
    const Real fluid = Real(1) - b;
    const Real relax = fluid * omega;
    if constexpr (Forced) {
      Real uF(0);
      unroll<d>([&](auto a) { uF += ctx.u[a] * ctx.force[a]; });
      const Real source = fluid * (Real(1) - Real(0.5) * omega);
      unroll<q>([&](auto i) {
        f[i] += relax * (feq[i] - f[i]) + solid[i] + source * guo_source<L, i>(ctx.u, ctx.force, uF);
      });
    } else {
      unroll<q>([&](auto i) { f[i] += relax * (feq[i] - f[i]) + solid[i]; });
    }
  }

  coverage_type* coverage_ = nullptr;
};

}  // namespace mrfluid
