// Two-relaxation-time (TRT) collision (Ginzburg, Verhaeghe & d'Humieres, Commun. Comput. Phys.
// 3:427, 2008) with Guo forcing, as a CollisionModel beside mrfluid::bgk.
//
// With f_i^+- = (f_i +- f_ibar) / 2 (i-bar the opposite direction), the same for f^eq and for the
// Guo source S_i (lbm/forcing.hpp; S^+ is its even part w (9 (c.u)(c.F) - 3 u.F), S^- its odd part
// 3 w c.F):
//
//   f_i* = f_i - w+ (f_i^+ - f_i^eq+) - w- (f_i^- - f_i^eq-) + (1 - w+/2) S_i^+ + (1 - w-/2) S_i^-
//
// w+ = 1/tau+ sets the viscosity, nu = (tau+ - 1/2)/3 (the fluid's tau, fluid_params::tau, is
// tau+); w- = 1/tau- follows from the "magic" parameter Lambda = (tau+ - 1/2)(tau- - 1/2), held by
// the policy (default 3/16). Steady solutions with bounce-back walls depend on Lambda only, not on
// tau+ alone: at Lambda = 3/16 the half-way bounce-back wall of a Poiseuille flow sits exactly
// half-way (no slip; Ginzburg & d'Humieres, PRE 68:066614, 2003), for any viscosity. At Lambda = (tau -
// 1/2)^2 TRT is BGK (up to rounding). Mass: f_0^eq = rho minus the other equilibria, as in bgk.
//
// Inside mrfluid::psm (psm<trt>) the fluid part of a covered node relaxes with TRT through the
// weighted hook below; the solid weighting B(gamma, tau) and the Holdych solid operator use
// tau = tau+ (docs/coupling.md).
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

class trt {
 public:
  /// Lambda = 3/16: no slip at half-way bounce-back walls, at any viscosity.
  static constexpr double default_magic = 3.0 / 16.0;

  trt() = default;
  /// Lambda = (tau+ - 1/2)(tau- - 1/2) > 0.
  explicit trt(double magic) : magic_(magic) {
    require(magic > 0.0 && std::isfinite(magic), "Lambda", magic,
            "the TRT magic parameter (tau+ - 1/2)(tau- - 1/2) must be positive and finite");
  }

  [[nodiscard]] double magic() const noexcept { return magic_; }

  /// The lattice kinematic viscosity, (tau+ - 1/2)/3: it depends on tau+ only.
  template <class Real>
  [[nodiscard]] static constexpr Real viscosity(Real tau) noexcept {
    return (tau - Real(0.5)) / Real(3);
  }
  /// tau- = 1/2 + Lambda / (tau+ - 1/2).
  [[nodiscard]] double tau_minus(double tau_plus) const noexcept { return 0.5 + magic_ / (tau_plus - 0.5); }
  /// w- = 1/tau- from w+ = 1/tau+.
  template <class Real>
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real omega_minus(Real omega_plus) const noexcept {
    const Real t = Real(1) / omega_plus - Real(0.5);
    return Real(1) / (Real(0.5) + Real(magic_) / t);
  }
  /// The optional prepare hook of the CollisionModel contract. trt keeps nothing: every path
  /// computes w- from ctx.omega, which lattice_fluid's loops (the plain ones and psm's run-cell
  /// ones, both vectorised) hoist out as loop-invariant, while a test of a cached value would be a
  /// branch per node and keep them scalar. Calling it changes no result.
  template <class Real>
  void prepare(Real /*omega_plus*/) noexcept {}

  /// The CollisionModel entry point (body force ctx.force applied).
  template <Lattice L, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE void collide(const collision_context<L, Real, Cell>& ctx,
                                     population_array<L, Real>& f) const noexcept {
    collide(ctx, f, std::true_type{});
  }

  /// The unforced entry point (ctx.force == 0: the force terms vanish at compile time).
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
    const rates<Real> k{ctx.omega, omega_minus(ctx.omega)};
    const Real usq15 = Real(1.5) * usq;
    Real feq_rest = ctx.rho;  // rho minus the others: sum_i f_i^eq = rho to one rounding (see bgk)
    relax_moving<Forced>(ctx, f, k, usq15, uF, feq_rest,
                         std::make_index_sequence<static_cast<std::size_t>(L::q) - 1>{});
    f[0] += k.plus * (feq_rest - f[0]);
    if constexpr (Forced) {
      f[0] += (Real(1) - Real(0.5) * k.plus) * guo_source<L, 0>(ctx.u, ctx.force, uF);
    }
  }

  /// The weighted hook of the CollisionModel contract (the fluid part of mrfluid::psm):
  /// relax_i = weight [w+ (feq_i^+ - f_i^+) + w- (feq_i^- - f_i^-)],
  /// source_i = weight [(1 - w+/2) S_i^+ + (1 - w-/2) S_i^-].
  template <Lattice L, class Real, class Cell, bool Forced>
  MRFLUID_ALWAYS_INLINE void weighted_collision(const collision_context<L, Real, Cell>& ctx,
                                                const population_array<L, Real>& f,
                                                const population_array<L, Real>& feq, Real weight,
                                                population_array<L, Real>& relax,
                                                population_array<L, Real>& source,
                                                std::bool_constant<Forced>) const noexcept {
    constexpr auto q = static_cast<std::size_t>(L::q);
    const Real om = omega_minus(ctx.omega);
    const Real wp = weight * ctx.omega, wm = weight * om;
    Real uF(0);
    if constexpr (Forced)
      unroll<static_cast<std::size_t>(L::d)>([&](auto a) { uF += ctx.u[a] * ctx.force[a]; });
    const Real sp = weight * (Real(1) - Real(0.5) * ctx.omega);
    const Real sm = weight * (Real(1) - Real(0.5) * om);
    unroll<q>([&](auto i) {
      constexpr auto o = static_cast<std::size_t>(L::opposite[i]);
      const Real even = Real(0.5) * ((feq[i] - f[i]) + (feq[o] - f[o]));
      const Real odd = Real(0.5) * ((feq[i] - f[i]) - (feq[o] - f[o]));
      relax[i] = wp * even + wm * odd;
      if constexpr (Forced) {
        const Real si = guo_source<L, i>(ctx.u, ctx.force, uF), so = guo_source<L, o>(ctx.u, ctx.force, uF);
        source[i] = sp * (Real(0.5) * (si + so)) + sm * (Real(0.5) * (si - so));
      }
    });
  }

 private:
  template <class Real>
  struct rates {
    Real plus, minus;
  };

  // As in bgk: the directions as a fold over always-inline function templates, opposite pairs
  // computed together (the even and odd parts are exactly what TRT relaxes separately).
  template <bool Forced, Lattice L, class Real, class Cell, std::size_t... J>
  MRFLUID_ALWAYS_INLINE static void relax_moving(const collision_context<L, Real, Cell>& ctx,
                                                 population_array<L, Real>& f, const rates<Real>& k,
                                                 Real usq15, Real uF, Real& feq_rest,
                                                 std::index_sequence<J...>) noexcept {
    (relax_pair<Forced, L, J + 1>(ctx, f, k, usq15, uF, feq_rest), ...);
  }
  template <bool Forced, Lattice L, std::size_t I, class Real, class Cell>
  MRFLUID_ALWAYS_INLINE static void relax_pair(const collision_context<L, Real, Cell>& ctx,
                                               population_array<L, Real>& f, const rates<Real>& k, Real usq15,
                                               Real uF, Real& feq_rest) noexcept {
    constexpr auto O = static_cast<std::size_t>(L::opposite[I]);
    if constexpr (I < O) {
      constexpr Real w = (L::template w<Real>)[I];
      static_assert((L::template w<Real>)[O] == w, "opposite directions must have equal weights");
      const Real cu = dot_c<L, I>(ctx.u);
      const Real wrho = w * ctx.rho;
      const Real even = wrho * (Real(1) + Real(4.5) * cu * cu - usq15);  // f_I^eq+ = f_O^eq+
      const Real odd = wrho * Real(3) * cu;                              // f_I^eq- = -f_O^eq-
      feq_rest -= even + odd + (even - odd);
      const Real fp = Real(0.5) * (f[I] + f[O]), fm = Real(0.5) * (f[I] - f[O]);
      const Real dp = k.plus * (even - fp), dm = k.minus * (odd - fm);
      f[I] += dp + dm;
      f[O] += dp - dm;
      if constexpr (Forced) {
        const Real cF = dot_c<L, I>(ctx.force);
        const Real s_even = (Real(1) - Real(0.5) * k.plus) * w * (Real(9) * cu * cF - Real(3) * uF);
        const Real s_odd = (Real(1) - Real(0.5) * k.minus) * w * Real(3) * cF;
        f[I] += s_even + s_odd;
        f[O] += s_even - s_odd;
      }
    }
  }

  double magic_ = default_magic;
};

}  // namespace mrfluid
