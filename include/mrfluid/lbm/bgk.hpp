// BGK single-relaxation-time collision (seed Eq. 3.5) with Guo forcing, as a CollisionModel.
//
//   f_i* = f_i - (1/tau) (f_i - f_i^eq) + (1 - 1/(2 tau)) S_i          (S_i: lbm/forcing.hpp)
//
// bgk is stateless: tau comes from the fluid (ctx.omega), so the policy costs no storage. Also
// here: the viscosity-relaxation relation of seed Eq. 3.10, nu = (tau - 1/2) h^2 / (3 dt).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/lattice/unroll.hpp"
#include "mrfluid/lbm/equilibrium.hpp"
#include "mrfluid/lbm/forcing.hpp"

namespace mrfluid {

struct bgk {
  /// The CollisionModel entry point (body force ctx.force applied).
  template <Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, Real, Cell>& ctx,
                                     population_array<L, Real>& f) const noexcept {
    collide(ctx, f, std::true_type{});
  }

  /// The optional entry point of the CollisionModel contract: with std::false_type the solver
  /// promises ctx.force == 0, and the force terms vanish at compile time (x * 0.0 cannot be folded
  /// away by the compiler under IEEE rules, so this saves real arithmetic in the unforced kernel).
  template <Lattice L, class Real, class Cell, bool Forced>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, Real, Cell>& ctx,
                                     population_array<L, Real>& f,
                                     std::bool_constant<Forced>) const noexcept {
    constexpr auto d = static_cast<std::size_t>(L::d);
    Real usq = sum_start<Real>, uF = sum_start<Real>;
    unroll<d>([&](auto a) {
      usq += ctx.u[a] * ctx.u[a];
      if constexpr (Forced) uF += ctx.u[a] * ctx.force[a];
    });
    const Real usq15 = Real(1.5) * usq;
    // The rest equilibrium is rho minus the others, so sum_i f_i^eq = rho holds to the rounding of
    // one sum: weights such as 1/9 are inexact in binary, and w_0 rho (...) would leave a biased
    // mass error of ~1e-16 per node update that accumulates linearly over a long run.
    Real feq_rest = ctx.rho;
    relax_moving<Forced>(ctx, f, usq15, uF, feq_rest,
                         std::make_index_sequence<static_cast<std::size_t>(L::q) - 1>{});
    const Real omega = ctx.omega;
    f[0] += omega * (feq_rest - f[0]);
    if constexpr (Forced) f[0] += (Real(1) - Real(0.5) * omega) * guo_source<L, 0>(ctx.u, ctx.force, uF);
  }

  /// The lattice kinematic viscosity of relaxation time tau, (tau - 1/2)/3 (seed Eq. 3.10).
  template <class Real>
  [[nodiscard]] static constexpr Real viscosity(Real tau) noexcept {
    return (tau - Real(0.5)) / Real(3);
  }

  /// The weighted hook of the CollisionModel contract (used by mrfluid::psm for its fluid part):
  /// relax_i = (weight omega)(feq_i - f_i), source_i = (weight (1 - omega/2)) S_i.
  template <Lattice L, class Real, class Cell, bool Forced>
  MRFLUID_ALWAYS_INLINE void weighted_collision(const collision_context<L, Real, Cell>& ctx,
                                                const population_array<L, Real>& f,
                                                const population_array<L, Real>& feq, Real weight,
                                                population_array<L, Real>& relax,
                                                population_array<L, Real>& source,
                                                std::bool_constant<Forced>) const noexcept {
    constexpr auto q = static_cast<std::size_t>(L::q);
    const Real omega = ctx.omega;
    const Real r = weight * omega;
    unroll<q>([&](auto i) { relax[i] = r * (feq[i] - f[i]); });
    if constexpr (Forced) {
      Real uF(0);
      unroll<static_cast<std::size_t>(L::d)>([&](auto a) { uF += ctx.u[a] * ctx.force[a]; });
      const Real s = weight * (Real(1) - Real(0.5) * omega);
      unroll<q>([&](auto i) { source[i] = s * guo_source<L, i>(ctx.u, ctx.force, uF); });
    }
  }

 private:
  // Direction loops as fold expressions over always-inline function templates (not lambdas):
  // gcc does not always inline a generic lambda called 19 times, and one call per direction and
  // node costs a factor of 3 in the D3Q19 kernel.
  template <bool Forced, Lattice L, class Real, class Cell, std::size_t... J>
  MRFLUID_ALWAYS_INLINE static void relax_moving(const collision_context<L, Real, Cell>& ctx,
                                                 population_array<L, Real>& f, Real usq15, Real uF,
                                                 Real& feq_rest, std::index_sequence<J...>) noexcept {
    (relax_pair<Forced, L, J + 1, Real, Cell>(ctx, f, usq15, uF, feq_rest), ...);
  }
  // Directions come in opposite pairs (c_o = -c_i): the even part w rho (1 + 4.5 (c.u)^2 - 1.5 u.u)
  // and the odd part 3 w rho c.u of the equilibrium (and of the Guo source) are computed once per
  // pair, which saves about a third of the arithmetic (D3Q19 is compute-bound).
  template <bool Forced, Lattice L, std::size_t I, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE static void relax_pair(const collision_context<L, Real, Cell>& ctx,
                                               population_array<L, Real>& f, Real usq15, Real uF,
                                               Real& feq_rest) noexcept {
    constexpr auto O = static_cast<std::size_t>(L::opposite[I]);
    if constexpr (I < O) {
      constexpr Real w = (L::template w<Real>)[I];
      static_assert((L::template w<Real>)[O] == w, "opposite directions must have equal weights");
      const Real cu = dot_c<L, I>(ctx.u);
      const Real wrho = w * ctx.rho;
      const Real even = wrho * (Real(1) + Real(4.5) * cu * cu - usq15);
      const Real odd = wrho * Real(3) * cu;
      const Real omega = ctx.omega;
      const Real feq_i = even + odd, feq_o = even - odd;
      feq_rest -= feq_i + feq_o;
      f[I] += omega * (feq_i - f[I]);
      f[O] += omega * (feq_o - f[O]);
      if constexpr (Forced) {
        const Real cF = dot_c<L, I>(ctx.force);
        const Real sf = Real(1) - Real(0.5) * omega;
        const Real s_even = w * (Real(9) * cu * cF - Real(3) * uF);
        const Real s_odd = w * Real(3) * cF;
        f[I] += sf * (s_even + s_odd);
        f[O] += sf * (s_even - s_odd);
      }
    }
  }
};

/// Lattice kinematic viscosity nu = (tau - 1/2) / 3 (seed Eq. 3.10 with h = dt = 1).
template <class Real>
[[nodiscard]] constexpr Real lattice_viscosity(Real tau) {
  require(tau > Real(0.5), "tau", tau, "the relaxation time must exceed 1/2");
  return (tau - Real(0.5)) / Real(3);
}

/// tau from a physical viscosity (seed Eq. 3.10): tau = 1/2 + 3 nu dt / h^2. All inputs > 0.
[[nodiscard]] inline double tau_from_viscosity(double nu, double h, double dt) {
  require(nu > 0.0 && std::isfinite(nu), "nu", nu, "the kinematic viscosity must be positive");
  require(h > 0.0 && std::isfinite(h), "h", h, "the lattice spacing must be positive");
  require(dt > 0.0 && std::isfinite(dt), "dt", dt, "the time step must be positive");
  return 0.5 + 3.0 * nu * dt / (h * h);
}
/// The former name of tau_from_viscosity.
[[nodiscard, deprecated("use tau_from_viscosity(nu, h, dt)")]] inline double relaxation_time(double nu,
                                                                                             double h,
                                                                                             double dt) {
  return tau_from_viscosity(nu, h, dt);
}

}  // namespace mrfluid
