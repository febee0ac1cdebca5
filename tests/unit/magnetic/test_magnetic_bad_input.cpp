// Issue 16, magnetic: models that would silently do nothing (a cutoff below the contact distance,
// mu_r = 1 in every solver) and errors reported in the user's terms (magnetic cutoff, skin, box).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "magnetic_test_helpers.hpp"
#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/jacobi.hpp"
#include "mrfluid/magnetic/magnetic_interaction.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;

TEST_CASE("bad input, magnetic: a cutoff below the contact distance 2R is refused, naming the cutoff") {
  CHECK_THROWS_WITH_AS(fixed_dipole<2>({magnetic_properties<2>::seed(), 1.5, 0.0}),
                       doctest::Contains("fixed_dipole.cutoff_radii = 1.5"), invalid_parameter);
  CHECK_THROWS_WITH_AS(mutual_dipole<2>({magnetic_properties<2>::seed(), 1.9, 0.0, on_failure::fall_back}),
                       doctest::Contains("mutual_dipole.cutoff_radii = 1.9"), invalid_parameter);
  // an absolute cutoff below 2 R_max, refused where the particles are known
  const periodic_box<2> box(V2::Zero(), V2(30, 30), {true, true});
  particle_set<2> p;
  p.add(V2(5, 5), 1.0, 7000);
  p.add(V2(7.5, 5), 1.0, 7000);
  const fixed_dipole<2> model({magnetic_properties<2>::seed(), 4.0, 1.5});  // r_c = 1.5 < 2R = 2
  CHECK_THROWS_WITH_AS(magnetic_interaction<fixed_dipole<2>>(model, box, p, 0.25),
                       doctest::Contains("magnetic cutoff r_c = 1.5"), invalid_parameter);
  // at 2R it is accepted
  const fixed_dipole<2> ok({magnetic_properties<2>::seed(), 4.0, 2.0});
  CHECK_NOTHROW(magnetic_interaction<fixed_dipole<2>>(ok, box, p, 0.25));
}

TEST_CASE(
    "bad input, magnetic: cutoff + skin beyond half the box is reported as such, not as cell_list.range") {
  const periodic_box<2> box(V2::Zero(), V2(10, 10), {true, true});
  particle_set<2> p;
  p.add(V2(1, 1), 1.0, 7000);
  const fixed_dipole<2> model({magnetic_properties<2>::seed(), 4.0, 0.0});  // r_c = 4, + skin 1.5 > 5
  try {
    magnetic_interaction<fixed_dipole<2>> m(model, box, p, 1.5);
    FAIL("accepted a cutoff + skin beyond half the box");
  } catch (const invalid_parameter& e) {
    const std::string what = e.what();
    CHECK(e.parameter() == "magnetic cutoff r_c + skin");
    CHECK(what.find("magnetic cutoff r_c = 4") != std::string::npos);
    CHECK(what.find("skin 1.5") != std::string::npos);
    CHECK(what.find("L = 10") != std::string::npos);
    CHECK(what.find("cell_list") == std::string::npos);
  }
  CHECK_THROWS_WITH_AS(magnetic_interaction<fixed_dipole<2>>(model, box, p, -1.0),
                       doctest::Contains("magnetic skin"), invalid_parameter);
}

TEST_CASE("mu_r = 1 (beta = 0): every solver returns zero moments at once, no NaN, no iterations") {
  const periodic_box<2> box(V2::Zero(), V2(20, 20), {true, true});
  const auto p = test::random_packing(box, 40, 1.0, 3);
  const auto pairs = test::pairs_within(box, p, 4.0);
  auto mp = magnetic_properties<2>::seed();
  mp.mu_p = mp.mu_f;  // mu_r = 1
  REQUIRE(mp.C_p(1.0) == 0.0);
  std::vector<double> cp(p.size(), mp.C_p(1.0));
  dipole_system<2> sys;
  sys.build(p.position, cp, box, pairs, 4.0, mp.H0);
  CHECK(sys.inert());
  const auto check = [&](auto solver) {
    std::vector<V2> m(p.size(), V2(1, 2));  // a warm start that is not the answer
    const solve_result r = solver.solve(sys, std::span<V2>(m));
    CHECK(r.converged());
    CHECK(r.iterations == 0);
    CHECK(r.residual == 0.0);
    for (const V2& mi : m) CHECK(mi == V2::Zero());
  };
  check(gauss_seidel{});
  check(jacobi{});
  check(conjugate_gradient{});
  // the point-dipole models at mu_r = 1: zero moments and forces, at once (issue 16: beta = 0 is a
  // valid, trivial case), also from a warm start that is not the answer
  mutual_dipole<2> mutual({mp, 4.0, 0.0, on_failure::throw_error});
  auto w = p;
  for (auto& m : w.moment) m = V2(1, 2);
  const magnetic_report rep = mutual.update_moments(w, box, pairs);
  CHECK(rep.iterations == 0);
  CHECK_FALSE(rep.fell_back);
  mutual.accumulate_forces(w, box, pairs);
  for (std::size_t i = 0; i < w.size(); ++i) {
    CHECK(w.moment[i] == V2::Zero());
    CHECK(w.force[i] == V2::Zero());
  }
  fixed_dipole<2> fixed({mp, 4.0, 0.0});
  auto q = p;
  fixed.update_moments(q, box, pairs);
  fixed.accumulate_forces(q, box, pairs);
  for (std::size_t i = 0; i < q.size(); ++i) {
    CHECK(q.moment[i] == V2::Zero());
    CHECK(q.force[i] == V2::Zero());
  }
}
