// fixed_dipole and mutual_dipole as MagneticModel policies: moments, forces into the particle
// array, periodic images, translation invariance, cutoff checks.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "magnetic_test_helpers.hpp"
#include "mrfluid/concepts/magnetic_model.hpp"
#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/jacobi.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;
constexpr double mu0 = 4e-7 * pi;
static_assert(!MagneticModel<int>);

TEST_CASE("fixed_dipole: moments C_p H0, forces added to the particle array, Newton's third law") {
  const periodic_box<3> box(V3::Zero(), V3(20, 20, 20), {true, true, true});
  auto p = test::random_packing(box, 60, 1.0, 7);
  fixed_dipole<3> model({magnetic_properties<3>::seed(), 4.0, 0.0});
  CHECK(model.cutoff(p) == 4.0);
  const auto pairs = test::pairs_within(box, p, 4.0);
  const auto rep = model.update_moments(p, box, pairs);
  CHECK(rep.iterations == 0);
  for (const auto& m : p.moment)
    CHECK((m - magnetic_properties<3>::seed().primary_moment(1.0)).norm() == 0.0);
  for (auto& f : p.force) f = V3(1, 2, 3);  // accumulate adds, never clears
  model.accumulate_forces(p, box, pairs);
  V3 total = V3::Zero();
  double fmax = 0;
  for (auto& f : p.force) {
    f -= V3(1, 2, 3);
    total += f;
    fmax = std::max(fmax, f.norm());
  }
  CHECK(fmax > 0);
  CHECK(total.norm() <= 1e-12 * fmax * 60);  // third law pair by pair: only round-off of the sums
  CHECK(std::isfinite(model.energy(p, box, pairs)));
}

TEST_CASE("fixed_dipole: forces are minus the gradient of the model energy (many particles)") {
  const periodic_box<2> box(V2::Zero(), V2(30, 30), {true, true});
  auto p = test::random_packing(box, 40, 1.0, 11, 0.2);
  fixed_dipole<2> model({magnetic_properties<2>::seed(), 4.0, 0.0});
  const auto pairs = test::pairs_within(box, p, 6.0);  // skin: the model drops r >= r_c itself
  model.update_moments(p, box, pairs);
  model.accumulate_forces(p, box, pairs);
  const double h = 1e-6;
  for (std::size_t i : {0u, 7u, 23u}) {
    for (int a = 0; a < 2; ++a) {
      auto q = p;
      q.position[i][a] += h;
      const double up = model.energy(q, box, pairs);
      q.position[i][a] -= 2 * h;
      const double um = model.energy(q, box, pairs);
      // tolerance: O(h^2) truncation, and no pair crosses r_c within h (gap >= 0.2 R checked below)
      CHECK(p.force[i][a] ==
            doctest::Approx(-(up - um) / (2 * h)).epsilon(1e-6).scale(p.force[i].norm() + 1e-30));
    }
  }
}

TEST_CASE("periodic images: a particle at a corner feels the images across both edges") {
  const periodic_box<2> box(V2::Zero(), V2(10, 10), {true, true});
  particle_set<2> p;
  p.add(V2(0.5, 0.5), 0.4, 7000);  // A, the corner particle
  p.add(V2(9.5, 0.5), 0.4, 7000);  // across the x edge
  p.add(V2(0.5, 9.5), 0.4, 7000);  // across the y edge
  p.add(V2(9.5, 9.5), 0.4, 7000);  // across the corner
  auto mp = magnetic_properties<2>::seed();
  fixed_dipole<2> model({mp, 4.0, 0.0});
  const auto pairs = test::pairs_within(box, p, model.cutoff(p));
  CHECK(pairs.size() == 6);
  model.update_moments(p, box, pairs);
  model.accumulate_forces(p, box, pairs);
  const V2 m = mp.primary_moment(0.4);
  // force on A from each image: the source sits at A + d, so r = x_A - x_src = -d
  const V2 expect = dipole::force(mu0, m, m, V2(1, 0)) + dipole::force(mu0, m, m, V2(0, 1)) +
                    dipole::force(mu0, m, m, V2(1, 1));
  CHECK((p.force[0] - expect).norm() <= 1e-12 * expect.norm());
}

TEST_CASE("translating the system by a lattice vector (or any shift, wrapped) changes no force") {
  const periodic_box<3> box(V3::Zero(), V3(16, 14, 15), {true, true, true});
  auto p = test::random_packing(box, 80, 1.0, 3);
  mutual_dipole<3> model({magnetic_properties<3>::seed(), 4.0, 0.0, on_failure::throw_error},
                         gauss_seidel{{1e-13, 500}});
  auto pairs = test::pairs_within(box, p, 4.0);
  model.update_moments(p, box, pairs);
  model.accumulate_forces(p, box, pairs);
  double fmax = 0;
  for (const auto& f : p.force) fmax = std::max(fmax, f.norm());
  for (const V3& shift : {V3(16, -28, 45), V3(3.3, -7.1, 0.4)}) {
    auto q = p;
    for (auto& x : q.position) x = (shift.x() == 16 ? V3(x + shift) : box.wrap(x + shift));
    for (auto& f : q.force) f.setZero();
    for (auto& mm : q.moment) mm.setZero();
    const auto qp = test::pairs_within(box, q, 4.0);
    CHECK(qp.size() == pairs.size());
    model.update_moments(q, box, qp);
    model.accumulate_forces(q, box, qp);
    // round-off of x + L - (y + L) vs x - y, amplified by 1/r^4: 1e-9 of the largest force
    for (std::size_t i = 0; i < p.size(); ++i) CHECK((q.force[i] - p.force[i]).norm() <= 1e-9 * fmax);
  }
}

TEST_CASE("cutoff above half the periodic box is rejected; bad parameters named") {
  const periodic_box<2> box(V2::Zero(), V2(10, 10), {true, true});
  particle_set<2> p;
  p.add(V2(1, 1), 1.5, 7000);
  fixed_dipole<2> model({magnetic_properties<2>::seed(), 4.0, 0.0});  // r_c = 6 > 5
  CHECK_THROWS_AS(model.update_moments(p, box, {}), invalid_parameter);
  using P = fixed_dipole<2>::params;
  CHECK_THROWS_AS(fixed_dipole<2>(P{magnetic_properties<2>::seed(), -1.0, 0.0}), invalid_parameter);
  auto bad = magnetic_properties<2>::seed();
  bad.mu_p = 0;  // mu_r = 1 is a valid trivial case (test_magnetic_bad_input.cpp); mu_p = 0 is not
  CHECK_THROWS_AS(mutual_dipole<2>({bad, 4.0, 0.0, on_failure::fall_back}), invalid_parameter);
  CHECK_THROWS_AS(mutual_dipole<2>({magnetic_properties<2>::seed(), 4.0, 0.0, on_failure::fall_back},
                                   gauss_seidel{{-1.0, 10}})
                      .update_moments(p, box, {}),
                  invalid_parameter);
}

TEST_CASE("mutual_dipole: converged moments are parallel to the local field (no torque), reported") {
  const periodic_box<2> box(V2::Zero(), V2(30, 30), {true, true});
  auto p = test::random_packing(box, 150, 1.0, 5);
  auto mp = magnetic_properties<2>::seed();
  mp.H0 = 1.33e4 * V2(std::sin(0.3), std::cos(0.3));  // any direction
  mutual_dipole<2> model({mp, 4.0, 0.0, on_failure::throw_error}, gauss_seidel{{1e-12, 500}});
  const auto pairs = test::pairs_within(box, p, 4.0);
  const auto rep = model.update_moments(p, box, pairs);
  CHECK(rep.iterations > 1);
  CHECK(rep.residual <= 1e-12);
  CHECK(std::string(rep.solver) == "gauss_seidel");
  // the reported residual (from the last update, half a pass) is the true one: it differs from
  // the full recomputation by round-off only
  CHECK(std::abs(rep.residual - model.system().relative_residual(p.moment)) <= 1e-14);
  {
    auto q = test::random_packing(box, 150, 1.0, 5);
    mutual_dipole<2> loose({mp, 4.0, 0.0, on_failure::throw_error}, gauss_seidel{{1e-4, 500}});
    const double r = loose.update_moments(q, box, pairs).residual;
    const double full = loose.system().relative_residual(q.moment);
    CHECK(full > 1e-10);  // a residual well above round-off, so the comparison means something
    CHECK(r == doctest::Approx(full).epsilon(1e-9));
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const V2 h = mp.H0 + model.system().secondary_field(i, p.moment.data());
    const V2 m = p.moment[i];
    CHECK(std::abs(m.x() * h.y() - m.y() * h.x()) <= 1e-10 * m.norm() * h.norm());
  }
  // warm start from the solution: converged at the first sweep
  const auto again = model.update_moments(p, box, pairs);
  CHECK(again.iterations == 1);
}

TEST_CASE("coloured Gauss-Seidel: no two neighbours share a colour; the same moments as index order") {
  const periodic_box<3> box(V3::Zero(), V3(16, 14, 15), {true, true, true});
  auto p = test::random_packing(box, 160, 1.0, 11);
  const auto pairs = test::pairs_within(box, p, 4.0);
  auto mp = magnetic_properties<3>::seed();
  mp.mu_p = 100 * mp.mu_f;
  gauss_seidel coloured{{1e-12, 500}};
  coloured.order = sweep_order::coloured;
  mutual_dipole<3> by_colour({mp, 4.0, 0.0, on_failure::throw_error}, coloured);
  mutual_dipole<3> by_index({mp, 4.0, 0.0, on_failure::throw_error}, gauss_seidel{{1e-12, 500}});
  auto q = p;
  const auto rc = by_colour.update_moments(p, box, pairs);
  const auto ri = by_index.update_moments(q, box, pairs);
  const auto& sys = by_colour.system();
  REQUIRE(sys.coloured());
  REQUIRE(sys.colours() > 2);  // a real colouring, not one colour per sweep
  std::size_t rows = 0;
  for (std::size_t c = 0; c < sys.colours(); ++c) {
    rows += sys.colour_rows(c).size();
    for (std::uint32_t i : sys.colour_rows(c)) {
      CHECK(sys.colour(i) == c);
      for (const auto& k : sys.row(i)) CHECK(sys.colour(k.j) != c);  // the property the threads rely on
    }
  }
  CHECK(rows == p.size());
  // both orders converge to the one solution of A m = b: to the tolerance (1e-12) times the
  // condition of A, which at mu_r = 100 and these gaps stays below 1e3
  double scale = 0;
  for (const auto& m : q.moment) scale = std::max(scale, m.norm());
  for (std::size_t i = 0; i < p.size(); ++i) CHECK((p.moment[i] - q.moment[i]).norm() <= 1e-9 * scale);
  CHECK(rc.residual <= 1e-12);
  CHECK(ri.residual <= 1e-12);
  // the colour order's last-update residual is the true one, as the index order's
  CHECK(std::abs(rc.residual - sys.relative_residual(p.moment)) <= 1e-14);
  MESSAGE("iterations: index order " << ri.iterations << ", coloured " << rc.iterations << " ("
                                     << sys.colours() << " colours)");
  CHECK(rc.iterations <= ri.iterations + ri.iterations / 2 + 1);  // the ordering keeps the convergence
  // a coloured solver on a system built without its colouring is refused, naming the parameter
  dipole_system<3> plain;
  std::vector<double> cp(p.size(), mp.C_p(1.0));
  plain.build(p.position, cp, box, pairs, 4.0, mp.H0, dipole_solve_kind::parallel);
  CHECK_THROWS_AS(coloured.solve(plain, std::span<V3>(p.moment)), invalid_parameter);
}
