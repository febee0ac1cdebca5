// Guo forcing (Guo, Zheng & Shi, Phys. Rev. E 65:046308, 2002), lattice units (c_s^2 = 1/3).
//
// With a body-force density F (force per unit volume; F = rho g for an acceleration g):
//   velocity       u = (sum_i f_i c_i + F/2) / rho
//   source term    S_i = w_i [ 3 (c_i - u).F + 9 (c_i.u)(c_i.F) ]
//   collision      f_i* = f_i - omega (f_i - f_i^eq(rho, u)) + (1 - omega/2) S_i
// This recovers the Navier-Stokes equations with the force F to second order and makes the
// body-force Poiseuille flow between half-way bounce-back walls exactly parabolic (plus a
// tau-dependent slip, see tests/validation/lbm).
#pragma once

#include <array>
#include <cstddef>

#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/lbm/equilibrium.hpp"

namespace mrfluid {

/// S_i of Guo's scheme for a compile-time direction I; uF = u.F computed once per node.
template <Lattice L, std::size_t I, class Real>
MRFLUID_ALWAYS_INLINE constexpr Real guo_source(const std::array<Real, static_cast<std::size_t>(L::d)>& u,
                                                const std::array<Real, static_cast<std::size_t>(L::d)>& force,
                                                Real uF) noexcept {
  const Real cF = dot_c<L, I>(force);
  const Real cu = dot_c<L, I>(u);
  return (L::template w<Real>)[I] * (Real(3) * (cF - uF) + Real(9) * cu * cF);
}

/// The Guo velocity u = (j + F/2) / rho from the momentum j = sum_i f_i c_i.
template <std::size_t D, class Real>
MRFLUID_ALWAYS_INLINE constexpr std::array<Real, D> guo_velocity(const std::array<Real, D>& j, Real rho,
                                                                 const std::array<Real, D>& force) noexcept {
  const Real inv = Real(1) / rho;
  std::array<Real, D> u{};
  for (std::size_t a = 0; a < D; ++a) u[a] = (j[a] + Real(0.5) * force[a]) * inv;
  return u;
}

}  // namespace mrfluid
