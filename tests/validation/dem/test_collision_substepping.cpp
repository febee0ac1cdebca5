// Collision sub-stepping (dem/respa.hpp, dem/collision_substepping.hpp): energy conservation of
// undamped elastic collisions at 0.1 of the critical step (issue 3's criterion: relative drift below 1e-6
// over 1e4 steps), with pair and wall contacts and a slow external force, and exact agreement
// with plain velocity Verlet at the sub-step where every contact is resolved the same way.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <type_traits>
#include <vector>

#include "dem_phases.hpp"

#include <mrfluid/dem/contact/critical_time_step.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/observe/energy_drift.hpp>

namespace {

using v2 = Eigen::Vector2d;
using respa = mrfluid::respa<mrfluid::velocity_verlet>;
template <int Dim, class Integ>
using gas_system = mrfluid::dem_system<Dim, mrfluid::hertz<>, Integ>;

constexpr double R = 1e-3;     // 1 mm spheres
constexpr double rho = 7.8e3;  // steel-like density
const double m = rho * 4.0 / 3.0 * M_PI * R * R * R;
const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});

// Removes the mean velocity of a gas and returns its parameters: the critical step set by the
// stiffest contact possible, the Hertz stiffness at the maximum overlap of a head-on pair at twice
// the fastest speed.
template <int Dim>
mrfluid::dem_params<double> gas_params(mrfluid::particle_set<Dim>& p) {
  using vec = Eigen::Matrix<double, Dim, 1>;
  vec mean = vec::Zero();
  for (const auto& v : p.velocity) mean += v / static_cast<double>(p.size());
  double v_max = 0;
  for (auto& v : p.velocity) v -= mean, v_max = std::max(v_max, v.norm());
  mrfluid::dem_params<double> prm;
  prm.characteristic_overlap = law.max_overlap(2 * v_max, R / 2, m / 2) / R;
  return prm;
}

// 64 spheres at 20 % area fraction between a bottom and a top wall, periodic along x, Gaussian
// velocities (0.3 m/s per component, zero mean), the critical step of gas_params; integrated by
// Integ (velocity_verlet, or respa(M) for M contact sub-steps).
template <class Integ>
gas_system<2, Integ> make_gas(Integ integ) {
  constexpr int side = 8;
  const double L = std::sqrt(side * side * M_PI * R * R / 0.2);
  const double spacing = L / side;
  mrfluid::particle_set<2> p;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 0.3);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      p.add_with_mass(v2((a + 0.5 + jitter(rng)) * spacing, (b + 0.5 + jitter(rng)) * spacing), R, m,
                      v2(gauss(rng), gauss(rng)));
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(L, L), {true, false});
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1)),
                                           mrfluid::flat_wall<2>::make(v2(0, L), v2(0, -1))};
  const auto prm = gas_params(p);
  return gas_system<2, Integ>(p, box, law, law, walls, integ, prm);
}

struct energy_run {
  double drift;        // least-squares drift over the run, relative (observe/energy_drift.hpp)
  double end_to_end;   // |E_end / E_0 - 1|
  std::size_t opened;  // contacts opened (a lower bound on the collisions)
};

// Runs `steps` steps at 0.1 dt_cr recording kinetic + elastic energy and the contacts opened.
template <class System>
energy_run run_energy(System sys, int steps) {
  const double dt = sys.recommended_time_step();
  const double e0 = sys.kinetic_energy() + sys.potential_energy();
  mrfluid::energy_drift drift;
  drift.add(sys.time(), e0);
  std::size_t opened = 0, contacts = 0;
  double e = e0;
  for (int s = 0; s < steps; ++s) {
    sys.step(dt);
    if (sys.contacts() > contacts) opened += sys.contacts() - contacts;
    contacts = sys.contacts();
    e = sys.kinetic_energy() + sys.potential_energy();
    drift.add(sys.time(), e);
  }
  return {drift.relative(), std::abs(e / e0 - 1), opened};
}

// The 3D counterpart of make_gas: 64 spheres at 20 % volume fraction in a fully periodic cube.
template <class Integ>
gas_system<3, Integ> make_gas_3d(Integ integ) {
  using v3 = Eigen::Vector3d;
  constexpr int side = 4;
  const double L = std::cbrt(side * side * side * (4.0 / 3.0) * M_PI * R * R * R / 0.2);
  const double spacing = L / side;
  mrfluid::particle_set<3> p;
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss(0.0, 0.3);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b)
      for (int c = 0; c < side; ++c)
        p.add_with_mass(v3((a + 0.5 + jitter(rng)) * spacing, (b + 0.5 + jitter(rng)) * spacing,
                           (c + 0.5 + jitter(rng)) * spacing),
                        R, m, v3(gauss(rng), gauss(rng), gauss(rng)));
  const auto prm = gas_params(p);
  return {p, mrfluid::periodic_box<3>(v3::Zero(), v3::Constant(L), {true, true, true}), law, integ, prm};
}

}  // namespace

TEST_CASE(
    "collision sub-stepping: an elastic granular gas conserves energy to 1e-6 over 1e4 steps at 0.1 dt_cr") {
  // Plain velocity Verlet leaves ~1e-4 of the pair's energy in every Hertz collision at 0.1 dt_cr
  // (test_collisions.cpp), a random walk over the collisions. With 16 sub-steps the colliding
  // particles are integrated at 0.1/16 dt_cr, where the error per collision is ~4e-7 rms of the
  // pair's energy (measured on a 1D model), about 1/30 of that relative to this 64-particle gas:
  // a few hundred collisions stay well below 1e-6.
  const auto plain = run_energy(make_gas(mrfluid::velocity_verlet{}), 10000);
  const auto sub = run_energy(make_gas(respa(16)), 10000);
  MESSAGE("granular gas, 1e4 steps at 0.1 dt_cr, "
          << sub.opened << " contacts opened: drift " << plain.drift << " (plain), " << sub.drift
          << " (16 sub-steps); end to end " << plain.end_to_end << " / " << sub.end_to_end);
  REQUIRE(sub.opened >= 200);  // enough collisions (and wall hits) for the test to mean something
  CHECK(sub.drift < 1e-6);
  CHECK(sub.end_to_end < 1e-6);
  CHECK(plain.drift > 10 * sub.drift);  // the treatment is what meets the criterion
}

TEST_CASE("collision sub-stepping: a ball bouncing on a wall under gravity (a slow force) keeps its energy") {
  // r-RESPA: gravity kicks at the outer step, the wall contact at 1/16 of it. Energy =
  // kinetic + m g y + elastic; 25 bounces in 1e4 steps at 0.1 dt_cr (dt_cr at the impact overlap).
  const double v_impact = 0.5;
  const double overlap = law.max_overlap(v_impact, R, m);
  const double dt = 0.1 * mrfluid::critical_time_step(law, R, m, overlap);
  const double g = 2 * v_impact / (400 * dt);  // a bounce period of 400 steps
  const double height = v_impact * v_impact / (2 * g);
  auto run = [&](auto integ) {
    mrfluid::particle_set<2> p;
    p.add_with_mass(v2(0.05, R + height), R, m, v2::Zero());
    const mrfluid::periodic_box<2> box(v2(0, 0), v2(0.1, 0.1), {true, false});
    std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1))};
    mrfluid::dem_params<double> prm;
    prm.characteristic_overlap = overlap / R;
    gas_system<2, decltype(integ)> sys(p, box, law, law, walls, integ, prm);
    const auto gravity = [&](mrfluid::particle_set<2>& q) { q.force[0].y() -= q.mass[0] * g; };
    const auto energy = [&] {
      return sys.kinetic_energy() + m * g * sys.particles().position[0].y() + sys.potential_energy();
    };
    mrfluid::energy_drift drift;
    drift.add(sys.time(), energy());
    int bounces = 0;
    for (int s = 0; s < 10000; ++s) {
      const double vy = sys.particles().velocity[0].y();
      mrfluid::test::step_with(sys, dt, gravity);
      if (vy < 0 && sys.particles().velocity[0].y() >= 0) ++bounces;
      drift.add(sys.time(), energy());
    }
    return std::pair{drift.relative(), bounces};
  };
  const auto [plain, n_plain] = run(mrfluid::velocity_verlet{});
  const auto [sub, n_sub] = run(respa(16));
  MESSAGE("bouncing ball: " << n_sub << " bounces, drift " << plain << " (plain), " << sub
                            << " (16 sub-steps)");
  CHECK(n_sub >= 20);
  CHECK(sub < 1e-6);
  CHECK(plain > 10 * sub);
}

TEST_CASE("collision sub-stepping equals plain velocity Verlet at the sub-step: Newton's cradle") {
  // Five touching-but-for-a-sliver spheres, the first thrown at the second with an outer step of
  // 1.6 dt_cr (sub-steps of 0.1 dt_cr): each knock-on reaches the next sphere within one outer
  // step, so the resting sphere is not selected at the start of the step and the verification
  // must activate it and redo the step. The result equals plain velocity Verlet at dt / 16: the
  // same arithmetic for the particles in contact, a single exact drift for the others (round-off
  // only).
  const double v0 = 0.5;
  const double overlap = law.max_overlap(v0, R / 2, m / 2);
  const double dt_cr = mrfluid::critical_time_step(law, R / 2, m / 2, overlap);
  constexpr std::size_t M = 16;
  const double h = M * 0.1 * dt_cr;
  auto make = [&](auto integ) {
    constexpr bool plain = std::is_same_v<decltype(integ), mrfluid::velocity_verlet>;
    mrfluid::particle_set<2> p;
    p.add_with_mass(v2(0.01, 0.05), R, m, v2(v0, 0));
    double x = 0.01 + 2 * R + 3 * v0 * h;
    for (int k = 0; k < 4; ++k, x += 2 * R + 0.3 * v0 * h) p.add_with_mass(v2(x, 0.05), R, m, v2::Zero());
    const mrfluid::periodic_box<2> box(v2(0, 0), v2(0.1, 0.1), {});
    mrfluid::dem_params<double> prm;
    prm.characteristic_overlap = overlap / R;
    prm.allow_above_critical_time_step = plain;  // only the sub-stepped run steps at 1.6 dt_cr
    return gas_system<2, decltype(integ)>(p, box, law, integ, prm);
  };
  auto sub = make(respa(M));
  auto ref = make(mrfluid::velocity_verlet{});
  for (int s = 0; s < 40; ++s) {
    sub.step(h);
    for (std::size_t k = 0; k < M; ++k) ref.step(h / M);
  }
  double worst = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    worst = std::max(worst, (sub.particles().velocity[i] - ref.particles().velocity[i]).norm() / v0);
    worst = std::max(worst, (sub.particles().position[i] - ref.particles().position[i]).norm() / R);
  }
  MESSAGE("cradle: steps redone " << sub.integrator().redone_steps() << ", last sphere leaves at "
                                  << sub.particles().velocity[4].x() / v0 << " v0, worst difference "
                                  << worst);
  CHECK(sub.integrator().redone_steps() > 0);         // the verification path ran
  CHECK(worst < 1e-9);                                // round-off of the separate drifts only
  CHECK(sub.particles().velocity[4].x() > 0.5 * v0);  // the momentum went down the row
}

TEST_CASE("collision sub-stepping in 3D: a periodic gas of spheres conserves energy to 1e-6") {
  const auto plain = run_energy(make_gas_3d(mrfluid::velocity_verlet{}), 10000);
  const auto sub = run_energy(make_gas_3d(respa(16)), 10000);
  MESSAGE("3D gas: " << sub.opened << " contacts opened, drift " << plain.drift << " (plain), " << sub.drift
                     << " (16 sub-steps)");
  REQUIRE(sub.opened >= 100);
  CHECK(sub.drift < 1e-6);
  CHECK(plain.drift > 10 * sub.drift);
}
