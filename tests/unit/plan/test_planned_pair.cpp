// A planner-driven free-draining pair against the closed form of plan/dimensionless_groups.hpp,
// and the t_m scaling of the aggregation time (seed Sec. 6.1: the response scales with t_m).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "pair_scene.hpp"

using namespace mrfluid;

namespace {
scene_plan free_draining_plan(const physical_scene& s) {
  plan_choices c;
  c.magnetic = magnetic_choice::mutual;
  c.hydrodynamics = hydrodynamics_choice::free_draining;
  return plan_scene(s, {}, c);
}
}  // namespace

TEST_CASE("planned pair, free draining: the aggregation time is the mutual-dipole closed form") {
  const auto s = test::pair_scene();
  const auto p = free_draining_plan(s);
  const double t = test::free_draining_pair_time(p);
  const double exact =
      pair_approach_time_mutual(s.magnetic_time(), s.beta(), test::pair_start, test::pair_end);
  // ~2e4 explicit Euler steps of the overdamped equation (first order: error ~ 1 / steps of the
  // time) and Gauss-Seidel moments to 1e-9: 1e-3 is 20x the expected error (measured 9e-5).
  CHECK(t == doctest::Approx(exact).epsilon(1e-3));
}

TEST_CASE("planned pair, free draining: doubling H0 divides the time by 4, doubling eta doubles it") {
  const auto s = test::pair_scene();
  const double t = test::free_draining_pair_time(free_draining_plan(s));
  auto strong = s;
  strong.field *= 2;
  auto thick = s;
  thick.viscosity *= 2;
  // the same closed form in units of t_m, run at each plan's own step: 1e-3 as above
  CHECK(test::free_draining_pair_time(free_draining_plan(strong)) == doctest::Approx(t / 4).epsilon(1e-3));
  CHECK(test::free_draining_pair_time(free_draining_plan(thick)) == doctest::Approx(2 * t).epsilon(1e-3));
}

TEST_CASE(
    "planned shear cell: fluid_start = couette starts the plates' linear profile, which the lattice keeps") {
  const physical_scene s = test::sheared_chain_scene(0.5);
  plan_choices c;
  c.magnetic = magnetic_choice::mutual;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.start_fluid = fluid_start::couette;
  const auto plan = plan_scene(s, {}, c);
  CHECK(plan.start_fluid == fluid_start::couette);
  std::ostringstream record;
  plan.write_record(record);
  CHECK(record.str().find("fluid_start = couette") != std::string::npos);

  // the bare lattice of the plan: the profile is set exactly, and it is the lattice's steady state
  // (half-way bounce-back carries linear Couette flow exactly), so it stays to round-off
  lattice_fluid<D2Q9, bgk, double, aa_pattern> fluid(planned_fluid_params<2>(plan));
  start_in_couette_profile(fluid);
  const double uw = fluid.parameters().boundary[1].upper_velocity[0];
  const std::size_t ny = fluid.extent()[1];
  for (std::size_t y : {std::size_t{0}, ny / 2, ny - 1}) {
    CHECK(fluid.at({3, y}).u[0] == doctest::Approx(uw * (double(y) + 0.5) / double(ny)).epsilon(1e-14));
    CHECK(std::abs(fluid.at({3, y}).u[1]) < 1e-14 * uw);  // the equilibrium's moments, to round-off
  }
  fluid.run(500);
  double worst = 0;
  for (std::size_t y = 0; y < ny; ++y)
    worst = std::max(worst, std::abs(fluid.at({7, y}).u[0] - uw * (double(y) + 0.5) / double(ny)) / uw);
  MESSAGE("largest deviation from the linear profile after 500 steps: " << worst << " of the plate speed");
  CHECK(worst < 1e-12);  // measured 2.8e-14: round-off of 500 steps, nothing relaxes

  // make_planned_stepper starts its fluid that way for such a plan (and at rest without it), away
  // from the particle at the cell's left edge
  particle_set<2> one;
  one.add(Eigen::Vector2d(2 * s.radius, 0.5 * s.box[1]), s.radius, plan.particle_density);
  const auto planned = make_planned_stepper<test::tested_psm>(plan, one, test::chain_magnet(plan));
  const std::size_t xm = fluid.extent()[0] / 2;
  CHECK(planned.fluid().at({xm, ny / 2}).u[0] == doctest::Approx(uw * (double(ny / 2) + 0.5) / double(ny)));
  plan_choices rest = c;
  rest.start_fluid = fluid_start::rest;
  const auto at_rest =
      make_planned_stepper<test::tested_psm>(plan_scene(s, {}, rest), one, test::chain_magnet(plan));
  CHECK(at_rest.fluid().at({xm, ny / 2}).u[0] == 0.0);

  // a scene without plates has no Couette profile: refused by name
  physical_scene still = s;
  still.shear_rate = 0;
  still.duration_in = duration_unit::magnetic_times;
  CHECK_THROWS_WITH_AS((void)plan_scene(still, {}, c), doctest::Contains("fluid_start"), invalid_parameter);
}
