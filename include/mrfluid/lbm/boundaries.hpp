// Boundary description and the half-way bounce-back rules.
//
// Each axis is either periodic or closed by two flat walls, one half a lattice spacing beyond the
// first node and one half a spacing beyond the last node (half-way bounce-back: a channel of N
// fluid nodes across has width N). Axis x is always periodic; y (and z in 3D) may have walls.
//
// Moving wall (Ladd 1994): a population f_k* that leaves node x towards the wall returns as
//   f_opp(k)(x, t+1) = f_k*(x, t) + delta_opp(k),   delta_i = 2 w_i rho_0 (c_i . u_w) / c_s^2,
// with u_w the wall velocity (tangential only) and rho_0 the reference density.
// Momentum exchange: the force the fluid exerts on the wall through that link is
//   c_k (f_k* + f_opp(k)) = c_k (2 f_k* + delta_opp(k)),
// summed over all links crossing the wall (one value per wall, per time step).
#pragma once

#include <array>
#include <cstddef>

#include "mrfluid/concepts/lattice.hpp"

namespace mrfluid {

/// The boundary of one axis: periodic (walls == false) or two walls with their velocities.
template <int D, class Real>
struct axis_boundary {
  bool walls = false;
  std::array<Real, D> lower_velocity{};  ///< velocity of the wall at the low end of the axis
  std::array<Real, D> upper_velocity{};  ///< velocity of the wall at the high end of the axis
};

/// The largest accepted wall lattice Mach number |u_w| / c_s (compressibility errors grow as Ma^2;
/// accuracy needs much less, e.g. 0.05).
inline constexpr double max_wall_mach = 0.3;

/// delta_i = 2 w_i rho0 (c_i . u_w) / c_s^2 for a run-time direction i.
template <Lattice L, class Real>
constexpr Real bounce_back_correction(
    std::size_t i, Real rho0,
    const std::array<Real, static_cast<std::size_t>(L::d)>& wall_velocity) noexcept {
  Real cu(0);
  for (std::size_t a = 0; a < static_cast<std::size_t>(L::d); ++a) cu += Real(L::c[i][a]) * wall_velocity[a];
  return Real(2) * (L::template w<Real>)[i] * rho0 * cu / L::template cs2<Real>;
}

/// delta_i of every wall face (index 2 axis + side, side 0 the low end) for every direction i;
/// zero for the faces of periodic axes.
template <Lattice L, class Real>
constexpr std::array<std::array<Real, static_cast<std::size_t>(L::q)>, 2 * static_cast<std::size_t>(L::d)>
wall_corrections(const std::array<axis_boundary<L::d, Real>, static_cast<std::size_t>(L::d)>& boundary,
                 Real rho0) noexcept {
  std::array<std::array<Real, static_cast<std::size_t>(L::q)>, 2 * static_cast<std::size_t>(L::d)> delta{};
  for (std::size_t a = 1; a < static_cast<std::size_t>(L::d); ++a) {
    if (!boundary[a].walls) continue;
    for (std::size_t i = 0; i < static_cast<std::size_t>(L::q); ++i) {
      delta[2 * a][i] = bounce_back_correction<L>(i, rho0, boundary[a].lower_velocity);
      delta[2 * a + 1][i] = bounce_back_correction<L>(i, rho0, boundary[a].upper_velocity);
    }
  }
  return delta;
}

}  // namespace mrfluid
