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

/// All Q equilibria.
template <Lattice L, class Real>
constexpr std::array<Real, static_cast<std::size_t>(L::q)> equilibria(
    Real rho, const std::array<Real, static_cast<std::size_t>(L::d)>& u) noexcept {
  Real usq = sum_start<Real>;
  for (const Real ua : u) usq += ua * ua;
  const Real usq15 = Real(1.5) * usq;
  std::array<Real, static_cast<std::size_t>(L::q)> feq{};
  unroll<static_cast<std::size_t>(L::q)>([&](auto i) { feq[i] = equilibrium<L, i>(rho, u, usq15); });
  return feq;
}

}  // namespace mrfluid
