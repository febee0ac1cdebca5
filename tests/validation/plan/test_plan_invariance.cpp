// The planner keeps the physics: the resolved pair (PSM fluid, mutual dipoles) aggregates in the
// same time / t_m at two accelerations inside the bounds, and not when the bounds are broken on
// purpose (Re_p ~ 0.7, St = 1); the time scales with t_m (seed Sec. 6.1); a small chain-formation
// scene responds in the same time / t_m at two accelerations. docs/planning.md.
#include <doctest/doctest.h>

#include "mrfluid/observe/chains.hpp"
#include "mrfluid/observe/wall_stress.hpp"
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

TEST_CASE("plan invariance: the resolved pair's time scales with t_m (2 H0: / 4, 2 eta: x 2)") {
  const auto s = test::pair_scene();
  auto strong = s;
  strong.field *= 2;
  auto thick = s;
  thick.viscosity *= 2;
  const double t = test::resolved_pair_time(plan_scene(s, {}, mutual_resolved()));
  const double t_strong = test::resolved_pair_time(plan_scene(strong, {}, mutual_resolved()));
  const double t_thick = test::resolved_pair_time(plan_scene(thick, {}, mutual_resolved()));
  // Each run at its own plan: the same groups, so the same time / t_m within the invariance
  // tolerance above (1.5 %).
  CHECK(4 * t_strong == doctest::Approx(t).epsilon(0.015));
  CHECK(t_thick == doctest::Approx(2 * t).epsilon(0.015));
}

namespace {
// A small chain-formation scene: 12 spheres (R = 3h) at 9.4 % area fraction in a periodic
// 60h x 60h box, random start (seed 7), mutual dipoles r_c = 4R (the seed's), run for 60 t_m.
// Observables: the times at which the contact count first reaches 50 % and 90 % of its final
// value (the chain-formation response), in t_m, and the final contacts and chains.
using test::chain_magnet;

struct chain_result {
  double t50 = 0, t90 = 0;
  std::size_t contacts = 0, chains = 0;
};

chain_result small_chain_formation(const scene_plan& plan, double duration_tm) {
  REQUIRE(plan.collision == psm_variant::bgk_seed);
  {
    auto s = make_planned_stepper<test::tested_psm>(plan, random_planned_particles<2>(plan, 7),
                                                    chain_magnet(plan));
    const double tm = plan.scene.magnetic_time();
    std::vector<std::pair<double, std::size_t>> history;
    while (s.time() < duration_tm * tm) {
      s.step();
      if (s.steps() % 50 == 0) history.emplace_back(s.time() / tm, s.dem().contacts());
    }
    chain_result r;
    r.contacts = history.back().second;
    auto first_reaching = [&](std::size_t num, std::size_t den) {
      for (const auto& [t, c] : history)
        if (den * c >= num * r.contacts) return t;
      return history.back().first;
    };
    r.t50 = first_reaching(1, 2);
    r.t90 = first_reaching(9, 10);
    const auto& q = s.particles();
    cell_list<2> cl(s.dem().box(), 2.1 * plan.scene.radius);
    const auto pairs = cl.find_pairs(q.position);
    r.chains =
        find_chains(q, s.dem().box(), std::span<const index_pair>(pairs), planned_magnetism<2>(plan).H0, 0.05)
            .chains;
    return r;
  }
}
}  // namespace

TEST_CASE(
    "plan invariance: a small chain-formation scene responds in the same time / t_m at two accelerations") {
  physical_scene s;
  s.particles = 12;
  s.box = {60 * s.lattice_spacing, 60 * s.lattice_spacing, 0};
  s.duration = 60;
  s.duration_in = duration_unit::magnetic_times;
  const auto fast = plan_scene(s, {}, mutual_resolved());
  const auto slow = plan_scene(s, {}, mutual_resolved(fast.acceleration / 3));
  REQUIRE(slow.tau == doctest::Approx(fast.tau));
  const auto a = small_chain_formation(fast, s.duration), b = small_chain_formation(slow, s.duration);
  MESSAGE("t50 / t_m " << a.t50 << " vs " << b.t50 << ", t90 / t_m " << a.t90 << " vs " << b.t90
                       << ", contacts " << a.contacts << " vs " << b.contacts << ", chains " << a.chains
                       << " vs " << b.chains);
  // The same start and the same groups: the response times agree to the inertial corrections
  // (O(St), O(Re_p), ~2 %; measured 0.9 % over 150 t_m) plus the sampling every 50 steps
  // (0.05 t_m at the larger step); 3 % covers both. The chains that form are the same.
  REQUIRE(a.contacts > 0);
  CHECK(a.t50 == doctest::Approx(b.t50).epsilon(0.03));
  CHECK(a.t90 == doctest::Approx(b.t90).epsilon(0.03));
  CHECK(a.contacts == b.contacts);
  CHECK(a.chains == b.chains);
}

TEST_CASE(
    "plan invariance: a sheared chain's plate stress / (mu_f beta^2 H0^2) at one Mn, two accelerations") {
  const physical_scene s = test::sheared_chain_scene(0.05);
  const auto fast = plan_scene(s, {}, mutual_resolved());
  const auto slow = plan_scene(s, {}, mutual_resolved(fast.acceleration / 3));
  REQUIRE(slow.tau == doctest::Approx(fast.tau));
  const double a = test::sheared_chain_stress(fast), b = test::sheared_chain_stress(slow);
  const double newtonian = s.viscosity * s.shear_rate / magnetic_stress(s.mu_f, s.beta(), s.field);
  MESSAGE("sigma / sigma_m: " << a << " at acceleration " << fast.acceleration << ", " << b << " at "
                              << slow.acceleration << " (carrier alone: " << newtonian << ")");
  CHECK(a == doctest::Approx(b).epsilon(0.03));
  CHECK(a > newtonian);  // the chain adds to the carrier's stress
}

TEST_CASE(
    "plan invariance: a sheared chain's plate stress, fluid at rest and Re_W 0.5 against the Couette start "
    "and Re_W 2") {
  // Mn 0.5: the channel-Reynolds bound sets the step, so Re_W 2 is a 4x larger step
  const physical_scene s = test::sheared_chain_scene(0.5);
  const auto rest = plan_scene(s, {}, mutual_resolved());
  plan_bounds loose;
  loose.channel_reynolds = 2;
  plan_choices couette = mutual_resolved();
  couette.start_fluid = fluid_start::couette;
  const auto fast = plan_scene(s, loose, couette);
  REQUIRE(fast.tau == doctest::Approx(rest.tau));
  REQUIRE(fast.acceleration > 3.5 * rest.acceleration);
  const double a = test::sheared_chain_stress(rest, 1.0, 2.0), b = test::sheared_chain_stress(fast, 1.0, 2.0);
  MESSAGE("sigma / sigma_m over strain 1-2: " << a << " at rest, Re_W 0.5 (acceleration " << rest.acceleration
                                              << "); " << b << " Couette start, Re_W 2 (" << fast.acceleration
                                              << ")");
  // Past the chain's own transient the plate's stress lags the bulk by ~Re_W / pi^2 strain (momentum
  // crossing the gap), which a 1-strain average of a near-steady stress hardly sees: measured 0.17 %
  // here and 0.05-0.2 % over strain 1-4 in the small cell (docs/planning.md, where the transient,
  // strain 0.25-1, differs by 1.2 %); 1 % is the tolerance.
  CHECK(b == doctest::Approx(a).epsilon(0.01));
}

TEST_CASE("plan: the superposition operator with free particles is detected and stopped, not run on") {
  // docs/coupling.md: the hydrodynamic force on a free particle oscillates and grows with the
  // superposition solid operator. The run must stop with a named error (a blow-up, a density out of
  // range or a diverging moment solver) within the plan's steps, never finish with garbage.
  const auto s = test::pair_scene();
  auto c = mutual_resolved();
  c.collision = psm_variant::bgk_superposition;
  plan_bounds b;
  b.min_density_ratio = 7;  // the seed's ratio: unstable all the same
  const auto plan = plan_scene(s, b, c);
  CHECK(std::any_of(plan.reasons.begin(), plan.reasons.end(),
                    [](const std::string& r) { return r.find("unstable") != std::string::npos; }));
  bool stopped = false;
  try {
    (void)test::resolved_pair_time<psm<bgk, psm_weighting::noble_torczynski, psm_solid::superposition>>(plan);
  } catch (const instability_error&) {
    stopped = true;
  } catch (const solver_divergence&) {
    stopped = true;
  }
  CHECK(stopped);
}
