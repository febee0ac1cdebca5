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

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/lbm/equilibrium.hpp"
#include "mrfluid/lbm/forcing.hpp"

namespace mrfluid {

struct bgk {
  template <Lattice L, class Real>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, Real>& ctx,
                                     population_array<L, Real>& f) const noexcept {
    constexpr auto d = static_cast<std::size_t>(L::d);
    Real usq(0), uF(0);
    unroll<d>([&](auto a) {
      usq += ctx.u[a] * ctx.u[a];
      uF += ctx.u[a] * ctx.force[a];
    });
    const Real usq15 = Real(1.5) * usq;
    const Real omega = ctx.omega;
    const Real source_factor = Real(1) - Real(0.5) * omega;
    // The rest equilibrium is rho minus the others, so sum_i f_i^eq = rho holds to the rounding of
    // one sum: weights such as 1/9 are inexact in binary, and w_0 rho (...) would leave a biased
    // mass error of ~1e-16 per node update that accumulates linearly over a long run.
    Real feq_rest = ctx.rho;
    unroll<static_cast<std::size_t>(L::q)>([&](auto i) {
      if constexpr (i != 0) {
        const Real feq = equilibrium<L, i>(ctx.rho, ctx.u, usq15);
        feq_rest -= feq;
        f[i] += omega * (feq - f[i]) + source_factor * guo_source<L, i>(ctx.u, ctx.force, uF);
      }
    });
    f[0] += omega * (feq_rest - f[0]) + source_factor * guo_source<L, 0>(ctx.u, ctx.force, uF);
  }
};

/// Lattice kinematic viscosity nu = (tau - 1/2) / 3 (seed Eq. 3.10 with h = dt = 1).
template <class Real>
[[nodiscard]] constexpr Real lattice_viscosity(Real tau) {
  require(tau > Real(0.5), "tau", tau, "the relaxation time must exceed 1/2");
  return (tau - Real(0.5)) / Real(3);
}

/// tau from a physical viscosity (seed Eq. 3.10): tau = 1/2 + 3 nu dt / h^2. All inputs > 0.
[[nodiscard]] inline double relaxation_time(double nu, double h, double dt) {
  require(nu > 0.0 && std::isfinite(nu), "nu", nu, "the kinematic viscosity must be positive");
  require(h > 0.0 && std::isfinite(h), "h", h, "the lattice spacing must be positive");
  require(dt > 0.0 && std::isfinite(dt), "dt", dt, "the time step must be positive");
  return 0.5 + 3.0 * nu * dt / (h * h);
}

}  // namespace mrfluid
