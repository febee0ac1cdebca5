// A planner-driven free-draining pair against the closed form of plan/dimensionless_groups.hpp,
// and the t_m scaling of the aggregation time (seed Sec. 6.1: the response scales with t_m).
#include <doctest/doctest.h>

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
