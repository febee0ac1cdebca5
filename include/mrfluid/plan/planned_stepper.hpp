// The resolved coupled stepper of a plan, built in one call from the planned components
// (plan/planned_components.hpp): the planned box, Hertz contacts with the softened modulus (and
// rigid plates in a shear cell), the planned DEM parameters, the planned lattice (streamed in
// place), central differences and the planned DEM sub-step; in a shear cell the magnetism is
// periodic across the plates unless the plan says otherwise (plan_choices::magnetism_across_plates),
// and the fluid starts at rest or in the plates' Couette profile (plan_choices::start_fluid).
//
//   with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
//     auto s = make_planned_stepper<Psm>(plan, random_planned_particles<2>(plan, seed), magnet);
//     ...
//   });
#pragma once

#include <utility>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/lattice/D3Q19.hpp"
#include "mrfluid/lbm/streaming.hpp"
#include "mrfluid/plan/planned_components.hpp"

namespace mrfluid {

/// The coupled stepper type of a planned resolved scene in Dim dimensions (Law: hertz<double>, or
/// planned_frictional_law_t<double> for a scene with friction: with_planned_contact_law).
template <int Dim, class Psm, class Magnet, class Law = hertz<double>>
using planned_stepper_t = coupled_stepper<std::conditional_t<Dim == 2, D2Q9, D3Q19>, Psm, Law, Magnet,
                                          central_difference, resolved_lattice, double, aa_pattern>;

/// Sets the fluid of a shear cell to its plates' steady Couette profile: at every node the
/// equilibrium at rho0 and u_x = v_wall (y + 1/2) / n_y (half-way bounce-back puts the plates half a
/// node beyond the first and last rows), with the plates' velocities taken from the lattice's
/// boundary parameters. Only the equilibrium is set: the viscous stress's non-equilibrium part
/// builds up within a few tau steps, which the start-up of any observer's average covers.
template <class Fluid>
void start_in_couette_profile(Fluid& fluid) {
  constexpr std::size_t D = Fluid::D;
  using real = typename Fluid::real;
  const auto& b = fluid.parameters().boundary[D - 1];
  require(b.walls, "fluid.boundary (last axis)", "periodic", "needs walls for a Couette profile");
  const auto n = static_cast<double>(fluid.extent()[D - 1]);
  fluid.initialize([&](const typename Fluid::coordinates& x) {
    const double s = (static_cast<double>(x[D - 1]) + 0.5) / n;  // 0 at the lower plate, 1 at the upper
    typename Fluid::state st{fluid.parameters().rho0, {}};
    for (std::size_t a = 0; a < D; ++a)
      st.u[a] = static_cast<real>((1 - s) * static_cast<double>(b.lower_velocity[a]) +
                                  s * static_cast<double>(b.upper_velocity[a]));
    return st;
  });
}

/// Builds the planned resolved scene with these particles and this magnetic model. A frictional
/// plan needs Law = planned_frictional_law_t<double> (refused with Hertz, not dropped).
template <class Psm, class Law = hertz<double>, int Dim, class Magnet>
[[nodiscard]] planned_stepper_t<Dim, Psm, Magnet, Law> make_planned_stepper(
    const scene_plan& plan, particle_set<Dim, double> particles, Magnet magnet) {
  using stepper_t = planned_stepper_t<Dim, Psm, Magnet, Law>;
  if constexpr (std::is_same_v<Law, hertz<double>>)
    require_frictionless(plan, "make_planned_stepper<Psm, hertz>");
  dem_system<Dim, Law, central_difference> dem(
      std::move(particles), planned_box<Dim>(plan), planned_pair_law<Law>(plan), planned_plate_law<Law>(plan),
      planned_walls<Dim>(plan), {}, planned_dem_params<double>(plan));
  // the planned DEM step is dt / n_s exactly; the margin keeps n_s from rounding up
  stepper_t s(typename stepper_t::fluid_type(planned_fluid_params<Dim>(plan)), plan.units(), std::move(dem),
              std::move(magnet), plan.dem_time_step * (1 + 1e-12));
  if (plan.scene.shear_rate > 0 && plan.magnetism_across_plates) s.set_magnetism_fully_periodic();
  if (plan.scene.shear_rate > 0 && plan.start_fluid == fluid_start::couette)
    start_in_couette_profile(s.fluid());
  return s;
}

}  // namespace mrfluid
