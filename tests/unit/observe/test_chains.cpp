// Chain statistics and steady-state detection.
#include <doctest/doctest.h>

#include <cmath>

#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/observe/chains.hpp"
#include "mrfluid/observe/steady_state.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;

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
