// The planner keeps the physics: the resolved pair (PSM fluid, mutual dipoles) aggregates in the
// same time / t_m at two accelerations inside the bounds, and not when the bounds are broken on
// purpose (Re_p ~ 0.7, St = 1); the time scales with t_m (seed Sec. 6.1). docs/planning.md.
#include <doctest/doctest.h>

#include "pair_scene.hpp"

using namespace mrfluid;

namespace {
plan_choices mutual_resolved(double acceleration = 0) {
  plan_choices c;
  c.magnetic = magnetic_choice::mutual;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.acceleration = acceleration;
  return c;
}
}  // namespace

TEST_CASE("plan invariance: the resolved pair's aggregation time / t_m at two accelerations") {
  const auto s = test::pair_scene();
  const double tm = s.magnetic_time();
  const auto fast = plan_scene(s, {}, mutual_resolved());
  const auto slow = plan_scene(s, {}, mutual_resolved(fast.acceleration / 4));
  REQUIRE(slow.tau == doctest::Approx(fast.tau));  // same tau: the same PSM drag error
  const double t_fast = test::resolved_pair_time(fast) / tm, t_slow = test::resolved_pair_time(slow) / tm;
  MESSAGE("aggregation time / t_m: " << t_fast << " at acceleration " << fast.acceleration << ", " << t_slow
                                     << " at " << slow.acceleration);
  // Inside the bounds the inertial corrections are O(St) ~ 5 % of t_m on a ~15 t_m approach and
  // Oseen's 3/8 Re_p ~ 1.2 %: 1.5 % covers both (measured 0.5 %).
  CHECK(t_fast == doctest::Approx(t_slow).epsilon(0.015));

  // Broken on purpose: 20x the largest acceleration (Re_p = 0.67, St = 1, Ma 0.047) with the
  // inertia bounds lifted: the approach is visibly slower (measured +10 %).
  plan_bounds lifted;
  lifted.particle_reynolds = 5;
  lifted.stokes = 5;
  const auto broken = plan_scene(s, lifted, mutual_resolved(20 * fast.acceleration));
  const double t_broken = test::resolved_pair_time(broken) / tm;
  MESSAGE("with the bounds broken (Re_p " << broken.groups[1].simulated << "): " << t_broken);
  CHECK(std::abs(t_broken / t_slow - 1) > 0.05);
}

TEST_CASE("plan invariance: the resolved pair's time scales with t_m (2 H0: / 4)") {
  const auto s = test::pair_scene();
  auto strong = s;
  strong.field *= 2;
  const double t = test::resolved_pair_time(plan_scene(s, {}, mutual_resolved()));
  const double t2 = test::resolved_pair_time(plan_scene(strong, {}, mutual_resolved()));
  // Each run at its own plan: the same groups, so the same time / t_m within the invariance
  // tolerance above (1.5 %).
  CHECK(4 * t2 == doctest::Approx(t).epsilon(0.015));
}
