// observe/wall_stress.hpp: the plate's shear stress in pascals, fluid and contact parts.
#include <doctest/doctest.h>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/observe/wall_stress.hpp"
#include "mrfluid/plan/planned_stepper.hpp"

using namespace mrfluid;

TEST_CASE("plate stress: a dilute sheared cell carries the carrier's eta gamma_dot, in pascals") {
  // One free sphere (R = 3h) in the middle of a 32h x 24h shear cell, no field effect worth
  // mentioning (H0 small), run for 2 strain units (the momentum crosses the gap in Re_W = 0.5).
  // A solid disc of area fraction 3.7 % stiffens the cell by O(phi) (2D Einstein: 2 phi = 7 %),
  // and a slip error of the bounce-back walls would show as a deficit: the fluid part must lie in
  // [1, 1.12] eta gamma_dot; a unit or sign error would be off by orders of magnitude. No
  // particle touches a plate, so the contact part is exactly zero.
  physical_scene sc;
  sc.particles = 1;
  sc.box = {32 * sc.lattice_spacing, 24 * sc.lattice_spacing, 0};
  sc.field = 1.0;
  sc.shear_rate = 100;
  sc.duration = 2;
  sc.duration_in = duration_unit::strain;
  plan_choices c;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.magnetic = magnetic_choice::fixed;
  plan_bounds b;
  b.magnetic_error = 1.0;
  const auto plan = plan_scene(sc, b, c);
  REQUIRE(plan.collision == psm_variant::bgk_seed);
  {
    using Psm = planned_psm_t<psm_variant::bgk_seed>;
    particle_set<2> p;
    p.add(Eigen::Vector2d(0.5 * sc.box[0], 0.5 * sc.box[1]), sc.radius, plan.particle_density);
    auto s = make_planned_stepper<Psm>(plan, std::move(p),
                                       fixed_dipole<2>({planned_magnetism<2>(plan), 4.0, 0.0}));
    for (std::size_t k = 0; k < plan.steps; ++k) s.step();
    const auto sigma = plate_shear_stress(s);
    const double newtonian = sc.viscosity * sc.shear_rate;
    CHECK(sigma.fluid / newtonian >= 1.0);
    CHECK(sigma.fluid / newtonian <= 1.12);
    CHECK(sigma.contacts == 0.0);
    CHECK(sigma.total() == sigma.fluid);
    MESSAGE("sigma / (eta gamma_dot) = " << sigma.fluid / newtonian);
  }
}
