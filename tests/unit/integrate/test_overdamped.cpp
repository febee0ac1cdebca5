// The overdamped integrator against the analytic approach of two fixed dipoles.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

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

// docs/chain_formation.md quotes the free-draining approach time of a pair from r0 = 8R to
// contact: t_m = eta / (mu_f beta^2 H0^2) ~ 0.45 ms, and for fixed dipoles
// t = t_m / 40 [(r0/R)^5 - 32] ~ 0.37 s (the closed form above with m = 4 pi beta R^3 H0 and
// gamma = 6 pi eta R on each sphere); the mutual model is a little faster (~0.36 s: the moments
// grow as the gap closes, by 33 % at contact, but the time is spent far apart). Both are run here through the
// library (overdamped Euler, 20000 steps: the first-order error, ~1e-3 at 2000 steps above, is ~1e-4) and
// checked against the doc's two printed digits: tolerance 1.4 % (half a unit in the last digit of 0.36 or
// 0.37).
namespace {
template <class Model>
double approach_time(Model& model, double R, double r0, double r1, double dt) {
  const periodic_box<2> box(V2::Constant(-1e-4), V2::Constant(1e-4), {});
  particle_set<2> p;
  p.add(V2(0, 0), R, 7000);
  p.add(V2(0, r0), R, 7000);
  const std::vector<index_pair> pairs{{0, 1}};
  overdamped<> integ(stokes_drag<>({0.1}));
  double t = 0;
  for (int k = 0; k < 10000000 && (p.position[1] - p.position[0]).norm() > r1; ++k) {
    integ.pre_force(p, dt);
    p.clear_forces();
    model.update_moments(p, box, pairs);
    model.accumulate_forces(p, box, pairs);
    integ.post_force(p, dt);
    t += dt;
  }
  return t;
}
}  // namespace

TEST_CASE("docs/chain_formation: free-draining approach from 8R to contact, t_m/40 [(r0/R)^5 - 32]") {
  const double R = 1.5e-6, eta = 0.1;
  const auto mp = magnetic_properties<2>::seed();
  const double t_m = eta / (mp.mu_f * mp.beta() * mp.beta() * mp.H0.squaredNorm());
  CHECK(t_m == doctest::Approx(0.45e-3).epsilon(0.014));  // doc: "t_m = 0.45 ms" (0.451)
  const double t_closed = t_m / 40 * (std::pow(8.0, 5) - 32);
  CHECK(t_closed == doctest::Approx(0.37).epsilon(0.014));  // doc: "≈ 0.37 s" (fixed dipoles; 0.369)
  fixed_dipole<2> fixed({mp, 20.0, 0.0});
  const double t_fixed = approach_time(fixed, R, 8 * R, 2 * R, t_closed / 20000);
  CHECK(t_fixed == doctest::Approx(t_closed).epsilon(1e-3));  // the closed form is the model's
  mutual_dipole<2> mutual({mp, 20.0, 0.0, on_failure::throw_error}, gauss_seidel{{1e-12, 500}});
  const double t_mutual = approach_time(mutual, R, 8 * R, 2 * R, t_closed / 20000);
  MESSAGE("fixed ", t_fixed, " s, mutual ", t_mutual, " s");
  CHECK(t_mutual < t_fixed);
  CHECK(t_mutual == doctest::Approx(0.36).epsilon(0.014));  // doc: "≈ 0.36 s" (mutual moments; 0.363)
}
