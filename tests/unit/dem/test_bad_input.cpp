// Bad input is rejected with an exception naming the parameter (particle index) and the value.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

using v2 = Eigen::Vector2d;
using law_t = mrfluid::linear_spring_dashpot<>;
using sys_t = mrfluid::dem_system<2, law_t, mrfluid::velocity_verlet>;

namespace {
const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, false});
const law_t law({.stiffness = 10.0});

mrfluid::particle_set<2> three() {
  mrfluid::particle_set<2> p;
  p.add(v2(1, 1), 0.5, 1.0);
  p.add(v2(3, 1), 0.5, 1.0);
  p.add(v2(5, 5), 0.5, 1.0);
  return p;
}
}  // namespace

TEST_CASE("bad input: non-positive radius or mass, naming the particle") {
  mrfluid::particle_set<2> p;
  CHECK_THROWS_WITH_AS(p.add(v2(1, 1), -0.5, 1.0), doctest::Contains("radius[0] = -0.5"),
                       mrfluid::invalid_parameter);
  p.add(v2(1, 1), 0.5, 1.0);
  CHECK_THROWS_WITH_AS(p.add_with_mass(v2(2, 2), 0.5, 0.0), doctest::Contains("mass[1] = 0"),
                       mrfluid::invalid_parameter);
  // values set directly in the arrays are caught when the system is built
  auto q = three();
  q.radius[2] = 0.0;
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("radius[2] = 0"), mrfluid::invalid_parameter);
  q = three();
  q.mass[1] = -2.0;
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("mass[1] = -2"), mrfluid::invalid_parameter);
  q = three();
  q.damping[0] = -1.0;
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("damping[0] = -1"), mrfluid::invalid_parameter);
  q = three();
  q.mass.pop_back();
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("mass.size()"), mrfluid::invalid_parameter);
}

TEST_CASE("bad input: non-positive modulus, Poisson ratio outside (-1, 0.5), bad linear parameters") {
  using h = mrfluid::hertz<>;
  CHECK_THROWS_WITH_AS(h({.youngs_modulus = -1e9, .poisson_ratio = 0.3}),
                       doctest::Contains("youngs_modulus = -1000000000"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(h({.youngs_modulus = 0.0, .poisson_ratio = 0.3}),
                       doctest::Contains("youngs_modulus = 0"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(h({.youngs_modulus = 1e9, .poisson_ratio = 0.5}),
                       doctest::Contains("poisson_ratio = 0.5"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(h({.youngs_modulus = 1e9, .poisson_ratio = -1.0}),
                       doctest::Contains("poisson_ratio = -1"), mrfluid::invalid_parameter);
  CHECK_NOTHROW(h({.youngs_modulus = 1e9, .poisson_ratio = 0.49}));
  CHECK_NOTHROW(h({.youngs_modulus = 1e9, .poisson_ratio = -0.99}));
  CHECK_THROWS_WITH_AS(h({1e9, 0.3}, {1e9, 0.7}), doctest::Contains("hertz.other.poisson_ratio = 0.7"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_AS(h({INFINITY, 0.3}, {INFINITY, 0.3}), mrfluid::invalid_parameter);  // both rigid
  CHECK_THROWS_AS(h({1e9, 0.3, -0.1}), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(law_t({.stiffness = -5.0}), doctest::Contains("stiffness = -5"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(law_t({.stiffness = 5.0, .restitution = 1.5}), doctest::Contains("restitution = 1.5"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_AS(law_t({.stiffness = 5.0, .restitution = 0.0}), mrfluid::invalid_parameter);
}

TEST_CASE("bad input: a particle outside the box") {
  auto p = three();
  p.position[1] = v2(3.0, 10.5);  // beyond the top of the walled axis
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("position[1] = "), mrfluid::invalid_parameter);
  p = three();
  p.position[2] = v2(-0.1, 5.0);  // outside along the periodic axis too (not silently wrapped)
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("position[2]"), mrfluid::invalid_parameter);
  p = three();
  p.position[0] = v2(NAN, 1.0);
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("position[0]"), mrfluid::invalid_parameter);
}

TEST_CASE("bad input: overlapping more than max_initial_overlap of the radius at start") {
  CHECK(mrfluid::default_max_initial_overlap == 0.05);
  auto p = three();
  p.position[1] = v2(1.985, 1.0);  // δ = 0.03 R: accepted
  CHECK_NOTHROW(sys_t(p, box, law));
  p.position[1] = v2(1.95, 1.0);  // δ = 0.1 R: rejected, naming the pair and δ/R
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("overlap[0,1] = 0.1"),
                       mrfluid::invalid_parameter);
  p = three();
  p.position[2] = p.position[0];  // coincident
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("overlap[0,2] = 2"), mrfluid::invalid_parameter);
  p = three();
  p.position[0] = v2(9.8, 1.0);
  p.position[1] = v2(0.1, 1.0);  // across the periodic edge from particle 0: δ = 0.7 = 1.4 R
  CHECK_THROWS_WITH_AS(sys_t(p, box, law), doctest::Contains("overlap[0,1] = 1.4"),
                       mrfluid::invalid_parameter);
  // against a wall
  p = three();
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1))};
  p.position[0] = v2(1.0, 0.4);  // δ = 0.2 R
  CHECK_THROWS_WITH_AS(sys_t(p, box, law, law, walls), doctest::Contains("wall_overlap[0] = 0.2"),
                       mrfluid::invalid_parameter);
  sys_t::params prm;
  prm.max_initial_overlap = 0.25;  // documented, adjustable
  CHECK_NOTHROW(sys_t(p, box, law, law, walls, {}, prm));
}
