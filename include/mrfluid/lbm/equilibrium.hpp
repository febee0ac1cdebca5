// The second-order equilibrium (seed Eq. 3.3 in lattice units, c = 1, c_s^2 = 1/3):
//   f_i^eq = w_i rho [1 + 3 c_i.u + (9/2)(c_i.u)^2 - (3/2) u.u]
// for every i including the rest direction (the seed's f_0^eq lacks the weight w_0; see docs/lbm.md).
#pragma once

#include <array>
#include <cstddef>

#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/lattice/unroll.hpp"

namespace mrfluid {

/// c_i . v for a compile-time direction I.
template <Lattice L, std::size_t I, class Real>
MRFLUID_ALWAYS_INLINE constexpr Real dot_c(
    const std::array<Real, static_cast<std::size_t>(L::d)>& v) noexcept {
  Real s = sum_start<Real>;
  unroll<static_cast<std::size_t>(L::d)>([&](auto a) {
    constexpr int ca = L::c[I][a];
    if constexpr (ca == 1) s += v[a];
    if constexpr (ca == -1) s -= v[a];
  });
  return s;
}

/// f_i^eq for one direction, given usq15 = (3/2) u.u (computed once per node by the caller).
template <Lattice L, std::size_t I, class Real>
MRFLUID_ALWAYS_INLINE constexpr Real equilibrium(Real rho,
                                                 const std::array<Real, static_cast<std::size_t>(L::d)>& u,
                                                 Real usq15) noexcept {
  const Real cu = dot_c<L, I>(u);
  return (L::template w<Real>)[I] * rho * (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - usq15);
}

/// All Q equilibria, equilibrium<L, i> for every i bit for bit. Opposite directions (c_o = -c_i)
/// share w rho, 3 c.u and 4.5 (c.u)^2: c_o.u is -(c_i.u) exactly (rounding is symmetric), so
/// 3 c_o.u = -(3 c_i.u) and (4.5 c_o.u) c_o.u = (4.5 c_i.u) c_i.u, and 1 + 3 c_o.u = 1 - 3 c_i.u.
template <Lattice L, class Real>
MRFLUID_ALWAYS_INLINE constexpr std::array<Real, static_cast<std::size_t>(L::q)> equilibria(
    Real rho, const std::array<Real, static_cast<std::size_t>(L::d)>& u) noexcept {
  Real usq = sum_start<Real>;
  for (const Real ua : u) usq += ua * ua;
  const Real usq15 = Real(1.5) * usq;
  std::array<Real, static_cast<std::size_t>(L::q)> feq{};
  unroll<static_cast<std::size_t>(L::q)>([&](auto i) {
    constexpr auto o = static_cast<std::size_t>(L::opposite[i]);
    if constexpr (i == o) {
      feq[i] = equilibrium<L, i>(rho, u, usq15);
    } else if constexpr (i < o) {
      static_assert((L::template w<Real>)[i] == (L::template w<Real>)[o],
                    "opposite directions must have equal weights");
      const Real cu = dot_c<L, i>(u);
      const Real wrho = (L::template w<Real>)[i] * rho;
      const Real cu3 = Real(3) * cu, sq = Real(4.5) * cu * cu;
      feq[i] = wrho * (Real(1) + cu3 + sq - usq15);
      feq[o] = wrho * (Real(1) - cu3 + sq - usq15);
    }
  });
  return feq;
}

}  // namespace mrfluid
