// observe/wall_stress.hpp: the plate's shear stress in pascals, fluid and contact parts.
#include <doctest/doctest.h>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/observe/wall_stress.hpp"
#include "mrfluid/plan/planned_components.hpp"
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
  c.magnetism_across_plates = false;  // a 24h gap is narrower than twice the cutoff and skin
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

TEST_CASE("shear cell: magnetism periodic across the plates makes a spanning chain an endless one") {
  // One straight chain of 8 touching spheres spans a 48h gap (W = 16R), fixed dipoles, r_c = 4R.
  // Across the plates (the seed's RVE) the end sphere sees the image of the other end at 2R, so
  // the pulls on it cancel as in an endless chain: zero to round-off. Bounded by the plates the end
  // sphere is pulled into the chain by its neighbours at 2R and 4R: at least the touching-pair
  // force (plan.touching_force) and at most 1 + 2^-4 of it plus round-off.
  physical_scene sc;
  sc.particles = 8;
  sc.box = {48 * sc.lattice_spacing, 48 * sc.lattice_spacing, 0};
  sc.shear_rate = 100;
  sc.duration = 1;
  sc.duration_in = duration_unit::strain;
  sc.typical_separation = 2 * sc.radius;
  plan_choices c;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.magnetic = magnetic_choice::fixed;
  plan_bounds b;
  b.magnetic_error = 1.0;
  using Psm = planned_psm_t<psm_variant::bgk_seed>;
  auto end_pull = [&](bool across) {
    c.magnetism_across_plates = across;
    const auto plan = plan_scene(sc, b, c);
    REQUIRE(plan.collision == psm_variant::bgk_seed);
    auto s = make_planned_stepper<Psm>(plan, spanning_planned_chains<2>(plan, 1),
                                       fixed_dipole<2>({planned_magnetism<2>(plan), 4.0, 0.0}));
    CHECK(s.magnetic_box().periodic(1) == across);
    s.step();  // builds the neighbour list
    auto q = s.particles();
    q.clear_forces();
    auto model = s.magnetic();
    const auto pairs = s.magnetism().pairs().pairs();
    (void)model.update_moments(q, s.magnetic_box(), pairs);
    model.accumulate_forces(q, s.magnetic_box(), pairs);
    return std::pair{q.force[0].y() / plan.touching_force, q.force[7].y() / plan.touching_force};
  };
  const auto [bottom_periodic, top_periodic] = end_pull(true);
  const auto [bottom_walls, top_walls] = end_pull(false);
  MESSAGE("end-sphere pull / touching force: across the plates "
          << bottom_periodic << ", " << top_periodic << "; bounded " << bottom_walls << ", " << top_walls);
  CHECK(std::abs(bottom_periodic) < 1e-5);  // the positions moved by one step: nearly exact
  CHECK(std::abs(top_periodic) < 1e-5);
  CHECK(bottom_walls >= 0.99);  // pulled up into the chain
  CHECK(bottom_walls <= 1.0 + 1.0 / 16 + 0.01);
  CHECK(top_walls <= -0.99);  // pulled down
}
