// The overdamped integrator against the analytic approach of two fixed dipoles.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;
constexpr double pi = std::numbers::pi;

// Two fixed dipoles aligned with the field approach under F = A / r^4 against drag gamma on
// each: dr/dt = -2 A / (gamma r^4), so t(r0 -> r1) = gamma (r0^5 - r1^5) / (10 A). Explicit
// Euler with 2000 steps: the first-order error is ~1e-3 of the time; tolerance 5e-3.
TEST_CASE("overdamped: two dipoles attract in the analytic time (Euler, first order)") {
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
