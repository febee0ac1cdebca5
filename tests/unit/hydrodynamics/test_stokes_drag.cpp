// Free-draining drag: the coefficients, the response time and the force policy.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "mrfluid/core/particles.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"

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
