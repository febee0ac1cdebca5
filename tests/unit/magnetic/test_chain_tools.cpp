// Free-draining drag, the overdamped integrator, chain statistics and steady-state detection.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "mrfluid/concepts/hydrodynamics.hpp"
#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/observe/chains.hpp"
#include "mrfluid/observe/steady_state.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;
constexpr double pi = std::numbers::pi;

TEST_CASE("stokes_drag: 6 pi eta R, 8 pi eta R^3, the seed particle's relaxation time 35 ns") {
  const stokes_drag<> d({0.1});
  CHECK(d.translational_coefficient(1.5e-6) == doctest::Approx(6 * pi * 0.1 * 1.5e-6).epsilon(1e-15));
  CHECK(d.rotational_coefficient(1.5e-6) ==
        doctest::Approx(8 * pi * 0.1 * std::pow(1.5e-6, 3)).epsilon(1e-15));
  particle_set<2> p;
  p.add(V2(0, 0), 1.5e-6, 7000);
  CHECK(d.response_time(p, 0) == doctest::Approx(3.5e-8).epsilon(1e-2));
  p.velocity[0] = V2(1e-3, -2e-3);
  p.omega[0] = 5.0;
  d.add_forces(p);
  CHECK((p.force[0] + d.translational_coefficient(1.5e-6) * V2(1e-3, -2e-3)).norm() == doctest::Approx(0.0));
  CHECK(p.torque[0] == doctest::Approx(-5.0 * d.rotational_coefficient(1.5e-6)));
  CHECK_THROWS_AS(stokes_drag<>({-1.0}), invalid_parameter);
}

// Two fixed dipoles aligned with the field approach under F = A / r^4 against drag gamma on
// each: dr/dt = -2 A / (gamma r^4), so t(r0 -> r1) = gamma (r0^5 - r1^5) / (10 A). Explicit
// Euler with 2000 steps: the first-order error is ~1e-3 of the time; tolerance 5e-3.
TEST_CASE("overdamped: two dipoles attract in the analytic time (Euler, first order)") {
  static_assert(Integrator<overdamped<>, particle_set<2, double>>);
  const double R = 1.5e-6, eta = 0.1;
  const auto mp = magnetic_properties<2>::seed();
  fixed_dipole<2> fm({mp, 20.0, 0.0});
  const periodic_box<2> box(V2::Constant(-1e-4), V2::Constant(1e-4), {});
  particle_set<2> p;
  const double r0 = 8 * R, r1 = 3 * R;
  p.add(V2(0, 0), R, 7000);
  p.add(V2(0, r0), R, 7000);
  const std::vector<index_pair> pairs{{0, 1}};
  const double m = mp.C_p(R) * 1.33e4, A = 6 * mp.mu_f * m * m / (4 * pi);
  const stokes_drag<> drag({eta});
  const double gamma = drag.translational_coefficient(R);
  const double t_exact = gamma * (std::pow(r0, 5) - std::pow(r1, 5)) / (10 * A);
  overdamped<> integ(drag);
  const double dt = t_exact / 2000;
  double t = 0;
  for (int k = 0; k < 100000 && (p.position[1] - p.position[0]).norm() > r1; ++k) {
    integ.pre_force(p, dt);
    p.clear_forces();
    fm.update_moments(p, box, pairs);
    fm.accumulate_forces(p, box, pairs);
    integ.post_force(p, dt);
    t += dt;
  }
  CHECK(t == doctest::Approx(t_exact).epsilon(5e-3));
  CHECK(std::abs(p.position[1].x()) < 1e-20);  // stays on the axis
  CHECK(integ.critical_time_step(R, 2.0) == doctest::Approx(gamma));
}

TEST_CASE("find_chains: counts, lengths, orientation, periodic unwrapping, spanning") {
  const double R = 1.0;
  const periodic_box<2> box(V2(0, 0), V2(40, 20), {true, true});
  particle_set<2> p;
  // a vertical chain of 4 across the y edge (y = 17, 19, 1, 3)
  for (double y : {17.0, 19.0, 1.0, 3.0}) p.add(V2(5, y), R, 1.0);
  // a horizontal pair
  p.add(V2(20, 10), R, 1.0);
  p.add(V2(22.05, 10), R, 1.0);  // within the 5 % contact tolerance
  // isolated particles
  p.add(V2(30, 5), R, 1.0);
  p.add(V2(35, 15), R, 1.0);
  // a column spanning the whole height (10 particles, spacing 2 in a box 20 high)
  for (int k = 0; k < 10; ++k) p.add(V2(12, 2.0 * k + 0.5), R, 1.0);
  cell_list<2> cl(box, 2.2);
  const auto pairs = cl.find_pairs(p.position);
  const auto s = find_chains(p, box, std::span<const index_pair>(pairs), V2(0, 1), 0.05);
  CHECK(s.chains == 3);
  CHECK(s.isolated == 2);
  CHECK(s.longest == 10);
  CHECK(s.spanning == 1);
  CHECK(s.mean_length == doctest::Approx((4 + 2 + 10) / 3.0));
  CHECK(s.label[0] == s.label[3]);
  CHECK(s.label[4] == s.label[5]);
  CHECK(s.label[6] == -1);
  // angles: 0 (vertical chain), 90 (horizontal pair), 0 (column) -> mean 30 deg
  CHECK(s.mean_orientation_deg == doctest::Approx(30.0).epsilon(1e-9));
  CHECK(s.weighted_orientation_deg == doctest::Approx(90.0 * 2 / 16).epsilon(1e-9));
}

TEST_CASE("steady_state_detector: response time at the last downward crossing of threshold * peak") {
  steady_state_detector<> d({0.01, 0.05, 0.25});
  // KE = exp(-t / tau) after a rise to the peak at t = 0.01: crosses 1 % of the peak at t = 0.01 + tau ln 100
  const double tau = 0.02;
  bool steady = false;
  double t = 0;
  for (; t < 1.0 && !steady; t += 1e-4) {
    const double ke = t < 0.01 ? t / 0.01 : std::exp(-(t - 0.01) / tau);
    steady = d.add(t, ke);
  }
  REQUIRE(steady);
  CHECK(d.response_time() == doctest::Approx(0.01 + tau * std::log(100.0)).epsilon(2e-3));
  CHECK(t >= d.response_time() + 0.05);
  // a spike above the threshold resets the clock
  steady_state_detector<> e({0.01, 0.05, 0.0});
  e.add(0, 1);
  e.add(0.1, 0.001);
  e.add(0.2, 0.5);
  e.add(0.3, 0.001);
  CHECK(!e.steady());
  CHECK(e.response_time() == doctest::Approx(0.3));
  CHECK(e.add(0.36, 0.001));
}
