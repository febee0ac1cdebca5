// The shear stress on a plate of a shear cell, in pascals: the fluid's momentum exchange on the
// lattice wall plus the particles' contact forces on the DEM wall, one observer (seed Sec. 6.2).
//
// The plate is the upper wall of the last lattice axis (the moving plate of planned_walls, DEM
// wall index 1) or the lower one. Its shear stress along the first axis is the force per area
// needed to hold it against the suspension, sigma = -F_x / A, with F the force the suspension
// exerts on it during the last step:
//   fluid     F_fluid from lattice_fluid::wall_force (lattice units; 2D: per unit depth), over
//             the plate's nodes, converted with the unit converter's stress unit;
//   contacts  F_contact from the DEM wall (N) over the plate's area; in 2D the particles are
//             spheres in a layer of depth 2R (the quasi-3D convention of seed Eq. 3.13), so the
//             area is L x 2R.
// At rest sigma is zero; for a Newtonian fluid it is eta gamma_dot (examples/sheared_channel).
#pragma once

#include <cstddef>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// The two parts of a plate's shear stress and their sum [Pa].
struct plate_stress {
  double fluid = 0;
  double contacts = 0;
  [[nodiscard]] double total() const noexcept { return fluid + contacts; }
};

/// Shear stress on the upper (`upper` = true) or lower plate of the coupled stepper `s` (a fluid
/// with walls across its last axis and particles with DEM walls 0 = lower, 1 = upper).
template <class Stepper>
[[nodiscard]] plate_stress plate_shear_stress(const Stepper& s, bool upper = true) {
  static_assert(Stepper::resolved, "plate_shear_stress: the stepper needs a resolved fluid with particles");
  constexpr int D = Stepper::dimension;
  const auto& fluid = s.fluid();
  const auto& units = s.exchange().units().fluid();
  const auto side = static_cast<std::size_t>(upper ? 1 : 0);
  const auto& walls = s.dem().walls();
  require(walls.size() >= 2, "dem.walls", walls.size(), "a shear cell needs the lower and the upper plate");
  double nodes = 1;  // the plate's lattice area (2D: its length in nodes)
  for (int a = 0; a + 1 < D; ++a) nodes *= static_cast<double>(fluid.extent()[static_cast<std::size_t>(a)]);
  plate_stress out;
  out.fluid = -units.stress_to_physical(fluid.wall_force(D - 1, side)[0] / nodes);
  const double h = units.lattice_spacing();
  double area = nodes * h;  // 2D: length; times the depth below
  if constexpr (D == 2) {
    area *= 2 * static_cast<double>(s.dem().max_radius());
  } else {
    area *= h;
  }
  out.contacts = -static_cast<double>(walls[side].force[0]) / area;
  return out;
}

}  // namespace mrfluid
