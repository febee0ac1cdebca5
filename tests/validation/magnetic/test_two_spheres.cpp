// Mutual dipoles, two touching spheres (seed Sec. 2.5.2): for chi -> infinity the moment rises by
// 1/3 and the attraction by 7/9 along the field; side by side the moment falls by 1/9 and the
// repulsion by 17/81. Isolated pair, x = beta R^3 / d^3: m_par = m0 / (1 - 2x), m_perp = m0 / (1 + x).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

using namespace mrfluid;
using V3 = Eigen::Vector3d;
using V2 = Eigen::Vector2d;
constexpr double mu0 = 4e-7 * std::numbers::pi;

template <int Dim, class Solver>
void check_pair(double chi, bool aligned, double moment_ratio, double force_ratio, double tol) {
  using vec = Eigen::Matrix<double, Dim, 1>;
  const periodic_box<Dim> box(vec::Constant(-50), vec::Constant(50), {});
  magnetic_properties<Dim> mp;
  mp.mu_f = mu0;
  mp.mu_p = chi * mu0;
  mp.H0.setZero();
  mp.H0[Dim - 1] = 1e4;
  const double R = 1.0;
  particle_set<Dim> p;
  vec sep = vec::Zero();
  sep[aligned ? Dim - 1 : 0] = 2 * R;  // touching
  p.add(vec::Zero(), R, 1.0);
  p.add(sep, R, 1.0);
  const std::vector<index_pair> pairs{{0, 1}};
  auto fixed = p;
  fixed_dipole<Dim> fm({mp, 4.0, 0.0});
  fm.update_moments(fixed, box, pairs);
  fm.accumulate_forces(fixed, box, pairs);
  Solver s;
  s.prm.tolerance = 1e-15;
  s.prm.max_iterations = 1000;
  mutual_dipole<Dim, double, Solver> mm({mp, 4.0, 0.0, on_failure::throw_error}, s);
  const auto rep = mm.update_moments(p, box, pairs);
  mm.accumulate_forces(p, box, pairs);
  CHECK(rep.converged);
  CHECK(p.moment[0].norm() / fixed.moment[0].norm() == doctest::Approx(moment_ratio).epsilon(tol));
  CHECK(p.moment[1].norm() / fixed.moment[1].norm() == doctest::Approx(moment_ratio).epsilon(tol));
  CHECK(p.force[1].norm() / fixed.force[1].norm() == doctest::Approx(force_ratio).epsilon(tol));
  // the sign is kept: attraction along the field, repulsion side by side
  CHECK(p.force[1].dot(sep) * fixed.force[1].dot(sep) > 0);
  CHECK((aligned ? p.force[1].dot(sep) < 0 : p.force[1].dot(sep) > 0));
  CHECK((p.force[0] + p.force[1]).norm() <= 1e-15 * p.force[1].norm());
}

// chi = 1e9: beta = 1 - 3/(chi + 2) differs from 1 by 3e-9, so the ratios differ from their limits by
// O(1e-9); 1e-6 relative (the brief's tolerance) is met with a wide margin.
TEST_CASE("two touching spheres, chi -> infinity: +1/3 moment, +7/9 attraction along the field") {
  check_pair<3, gauss_seidel>(1e9, true, 4.0 / 3.0, 16.0 / 9.0, 1e-6);
  check_pair<3, conjugate_gradient>(1e9, true, 4.0 / 3.0, 16.0 / 9.0, 1e-6);
  check_pair<2, gauss_seidel>(1e9, true, 4.0 / 3.0, 16.0 / 9.0, 1e-6);
  // +77.78 %
  CHECK(100 * (16.0 / 9.0 - 1) == doctest::Approx(77.78).epsilon(1e-4));
}

TEST_CASE("two touching spheres, chi -> infinity: -1/9 moment, -17/81 repulsion side by side") {
  check_pair<3, gauss_seidel>(1e9, false, 8.0 / 9.0, 64.0 / 81.0, 1e-6);
  check_pair<3, conjugate_gradient>(1e9, false, 8.0 / 9.0, 64.0 / 81.0, 1e-6);
  check_pair<2, gauss_seidel>(1e9, false, 8.0 / 9.0, 64.0 / 81.0, 1e-6);
  CHECK(100 * (1 - 64.0 / 81.0) == doctest::Approx(20.99).epsilon(1e-3));
}

TEST_CASE("two touching spheres at mu_r = 2000 and 5: the closed form to round-off") {
  for (double chi : {2000.0, 5.0}) {
    const double beta = (chi - 1) / (chi + 2), x = beta / 8;
    // tolerance 1e-12: the solver tolerance is 1e-15, the closed form is exact for point dipoles
    check_pair<3, gauss_seidel>(chi, true, 1 / (1 - 2 * x), 1 / ((1 - 2 * x) * (1 - 2 * x)), 1e-12);
    check_pair<3, gauss_seidel>(chi, false, 1 / (1 + x), 1 / ((1 + x) * (1 + x)), 1e-12);
  }
}
