// Couette flow: one wall at rest, the other moving tangentially (bounce-back with the wall-velocity
// momentum correction). Exact for any tau: u_j = U (j + 1/2) / N. The force on each wall from
// momentum exchange equals the shear stress rho nu U / H times the wall length (H = N).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "lbm_test_util.hpp"

using namespace lbm_test;

namespace {
template <class F>
F make_couette(std::size_t n, double tau, double u_top, double u_bottom, std::size_t wall_axis = 1) {
  typename F::params p;
  using R = typename F::real;
  if constexpr (F::D == 2) {
    p.extent = {5, n};
  } else {
    p.extent = {5, 2, 2};
    p.extent[wall_axis] = n;
  }
  p.tau = R(tau);
  p.boundary[wall_axis].walls = true;
  p.boundary[wall_axis].upper_velocity[0] = R(u_top);
  p.boundary[wall_axis].lower_velocity[0] = R(u_bottom);
  return F(p);
}
}  // namespace

// Tolerances. Profile 1e-10 relative (double): the linear profile is an exact steady solution of
// the discrete scheme, so only the transient (run to a 1e-13 change per 200 steps, see the
// Poiseuille test) and round-off remain. Float: the round-off floor of unshifted float populations
// (see the Poiseuille test): observed 2e-5 at most, 2e-4 accepted.
// Wall force 1 % (issue 2); it is in fact exact to round-off at steady state.
TEST_CASE_TEMPLATE("Couette: linear profile and wall shear stress by momentum exchange", F, d2_double_pull,
                   d2_double_aa, d2_float_pull, d2_float_aa, d3_double_pull, d3_double_aa, d3_float_aa) {
  const double profile_tol = is_double<F> ? 1e-10 : 2e-4;
  const std::size_t n = 16;
  const double U = 0.05;
  for (double tau : {0.7, 1.0, 1.3}) {
    CAPTURE(tau);
    F f = make_couette<F>(n, tau, U, 0.0);
    run_to_steady(f, 1, 0, is_double<F> ? 1e-13 : 1e-7, is_double<F> ? 200000 : 30000);
    const std::vector<double> u = profile(f, 1, 0);
    double err = 0;
    for (std::size_t j = 0; j < n; ++j)
      err = std::max(err, std::abs(u[j] - U * (double(j) + 0.5) / double(n)));
    MESSAGE("tau = " << tau << ": profile relative error " << err / U);
    CHECK(err / U < profile_tol);

    const double nu = (tau - 0.5) / 3.0, rho0 = 1.0;
    const double stress = rho0 * nu * U / double(n);
    double length = double(f.extent()[0]);
    if constexpr (F::D == 3) length *= double(f.extent()[2]);  // wall area in 3D
    const auto top = f.wall_force(1, 1), bottom = f.wall_force(1, 0);
    MESSAGE("tau = " << tau << ": top wall F_x/L = " << top[0] / length << ", analytic -" << stress);
    // The fluid drags the moving top wall backwards and the bottom wall forwards.
    CHECK(-top[0] / length == doctest::Approx(stress).epsilon(0.01));
    CHECK(bottom[0] / length == doctest::Approx(stress).epsilon(0.01));
    // Normal component: the pressure rho0 c_s^2 = 1/3 pushes the wall outwards (exact up to the
    // transient in double; float: the same 1e-3 round-off floor as the profile).
    MESSAGE("tau = " << tau << ": top wall F_y/L = " << top[1] / length);
    CHECK(top[1] / length == doctest::Approx(1.0 / 3.0).epsilon(is_double<F> ? 1e-9 : 1e-3));
  }
}

TEST_CASE_TEMPLATE("Couette: both walls moving, walls normal to z in 3D", F, d2_double_aa, d3_double_pull) {
  const std::size_t n = 12;
  const std::size_t axis = F::D == 3 ? 2 : 1;
  F f = make_couette<F>(n, 0.9, 0.03, -0.03, axis);
  run_to_steady(f, axis, 0, 1e-13, 200000);
  const std::vector<double> u = profile(f, axis, 0);
  double err = 0;
  for (std::size_t j = 0; j < n; ++j)
    err = std::max(err, std::abs(u[j] - (-0.03 + 0.06 * (double(j) + 0.5) / double(n))));
  CHECK(err / 0.03 < 1e-10);  // exact steady solution, as above
  const double nu = 0.4 / 3.0;
  double length = double(f.extent()[0]);
  if constexpr (F::D == 3) length *= double(f.extent()[1]);
  CHECK(-f.wall_force(axis, 1)[0] / length == doctest::Approx(nu * 0.06 / double(n)).epsilon(0.01));
}
