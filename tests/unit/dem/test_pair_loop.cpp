// The generic pair driver: displacement convention, cutoff, Newton's third law by construction,
// torques, and void evaluators on a const particle set.
#include <doctest/doctest.h>

#include <random>
#include <vector>

#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/dem/pair_loop.hpp>

using ps2 = mrfluid::particle_set<2>;
using v2 = ps2::vector;

TEST_CASE("pair_loop: d points from i to j across the periodic edge, r = |d|") {
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, true});
  ps2 p;
  p.add(v2(0.5, 5.0), 0.5, 1.0);
  p.add(v2(9.7, 5.0), 0.5, 1.0);
  const std::vector<mrfluid::index_pair> pairs{{0, 1}};
  int calls = 0;
  const ps2& cp = p;
  mrfluid::pair_loop(pairs, cp, box, [&](std::uint32_t i, std::uint32_t j, const v2& d, double r) {
    ++calls;
    CHECK(i == 0);
    CHECK(j == 1);
    CHECK(d.x() == doctest::Approx(-0.8));
    CHECK(d.y() == doctest::Approx(0.0));
    CHECK(r == doctest::Approx(0.8));
  });
  CHECK(calls == 1);
  mrfluid::pair_loop(
      pairs, cp, box, [&](auto, auto, const v2&, double) { ++calls; }, 0.5);
  CHECK(calls == 1);  // beyond the cutoff: not called
}

TEST_CASE("pair_loop: a returned force obeys Newton's third law exactly, total force is zero") {
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(30, 30), {true, true});
  ps2 p;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.0, 30.0);
  for (int k = 0; k < 400; ++k) p.add(v2(u(rng), u(rng)), 1.0, 1.0);
  mrfluid::cell_list<2> cells(box, 3.0);
  const auto pairs = cells.find_pairs(p.position);
  REQUIRE(!pairs.empty());
  // a non-central, non-symmetric test force: anything returned is applied as +F / -F
  mrfluid::pair_loop(pairs, p, box, [](auto i, auto j, const v2& d, double r) -> v2 {
    return v2(d.x() / (r * r) + 1e-3 * i, 0.37 * d.y() * r - 1e-3 * j);
  });
  v2 total = v2::Zero();
  double scale = 0;
  for (const auto& f : p.force) total += f, scale += f.norm();
  CHECK(total.norm() <= 1e-14 * scale);  // round-off of the final sum only
  // per pair the two contributions are bitwise opposite: recompute on a single pair
  ps2 q;
  q.add(v2(1, 1), 1, 1), q.add(v2(2.3, 1.7), 1, 1);
  const std::vector<mrfluid::index_pair> one{{0, 1}};
  mrfluid::pair_loop(one, q, box, [](auto, auto, const v2& d, double r) -> v2 { return d * (0.1 / r); });
  CHECK(q.force[0] == -q.force[1]);
}

TEST_CASE("pair_loop: pair_force adds torques to each particle") {
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, true});
  ps2 p;
  p.add(v2(1, 1), 0.5, 1.0);
  p.add(v2(2, 1), 0.5, 1.0);
  const std::vector<mrfluid::index_pair> pairs{{0, 1}};
  mrfluid::pair_loop(pairs, p, box, [](auto, auto, const v2& d, double) {
    return mrfluid::pair_force<2, double>{d, 0.25, -0.5};
  });
  CHECK(p.force[0].x() == doctest::Approx(1.0));
  CHECK(p.force[1].x() == doctest::Approx(-1.0));
  CHECK(p.torque[0] == doctest::Approx(0.25));
  CHECK(p.torque[1] == doctest::Approx(-0.5));
}
