// observe/plateau.hpp: the steady state of a signal that settles to a plateau.
#include <doctest/doctest.h>

#include <cmath>

#include "mrfluid/observe/plateau.hpp"

using namespace mrfluid;

TEST_CASE("plateau: an exponential approach with noise is steady once the transient is below the tolerance") {
  // v(x) = 10 + 5 exp(-x / 0.3) + 0.2 sin(37 x), sampled every 0.01 in blocks of 0.5, 4 blocks within
  // 5 %. The block means of the transient differ by 5 exp(-x/0.3) terms: block [0, 0.5) has mean
  // 10 + 5 (0.3/0.5)(1 - e^{-5/3}) = 12.44, far outside; from block [0.5, 1) on the transient adds
  // at most 0.5 to a block mean and the four-block spread is below 5 % of 10: the plateau starts at
  // 0.5. Its mean is 10 to within the transient's share over the run (x up to 6): 1 %.
  plateau_detector<> d({0.5, 4, 0.05});
  bool seen = false;
  for (int i = 0; i <= 600; ++i) {
    const double x = 0.01 * i;
    seen = d.add(x, 10 + 5 * std::exp(-x / 0.3) + 0.2 * std::sin(37 * x)) || seen;
  }
  CHECK(seen);
  REQUIRE(d.steady());
  CHECK(d.steady_from() == doctest::Approx(0.5));
  CHECK(d.mean() == doctest::Approx(10).epsilon(0.01));
  CHECK(d.spread() < 0.05);
  CHECK(d.block_means().size() == 12);
}

TEST_CASE("plateau: a ramp never settles; a strict tolerance waits for the transient to pass") {
  plateau_detector<> ramp({0.5, 4, 0.05});
  for (int i = 1; i <= 1000; ++i) ramp.add(0.01 * i, 0.01 * i);
  CHECK_FALSE(ramp.steady());
  CHECK(std::isnan(ramp.mean()));
  CHECK(std::isnan(ramp.steady_from()));

  plateau_detector<> strict({0.5, 4, 0.001});  // 0.1 %: the transient must fall below ~1e-2
  for (int i = 0; i <= 600; ++i) strict.add(0.01 * i, 10 + 5 * std::exp(-0.01 * i / 0.3));
  REQUIRE(strict.steady());
  CHECK(strict.steady_from() > 1.0);  // four block means agree within 0.01 only from x = 2
  CHECK(strict.mean() == doctest::Approx(10).epsilon(0.002));
}

TEST_CASE("plateau: a signal that rests and then climbs is steady but no longer holds") {
  // 10 for x < 0.5, then a ramp to 90 at x = 1 (the shape of a sheared structure that holds at
  // first and then loads up): blocks of 0.1, 4 within 5 %, latch on the rest at x = 0
  mrfluid::plateau_detector<> d({0.1, 4, 0.05});
  for (int k = 0; k <= 1000; ++k) {
    const double x = k * 1e-3;
    d.add(x, x < 0.5 ? 10.0 : 10.0 + 160.0 * (x - 0.5));
  }
  CHECK(d.steady());
  CHECK(d.steady_from() == doctest::Approx(0.0));
  CHECK(d.spread() > 1.0);  // the last block's mean is far above the plateau's
  CHECK_FALSE(d.holds());
  // a plateau that stays within the tolerance holds
  mrfluid::plateau_detector<> flat({0.1, 4, 0.05});
  for (int k = 0; k <= 1000; ++k) flat.add(k * 1e-3, 10.0 + 0.2 * std::sin(0.05 * k));
  CHECK(flat.holds());
}

TEST_CASE("plateau: bad parameters and samples are refused by name") {
  CHECK_THROWS_AS(plateau_detector<>({0.0, 4, 0.05}), invalid_parameter);
  CHECK_THROWS_AS(plateau_detector<>({0.5, 1, 0.05}), invalid_parameter);
  CHECK_THROWS_AS(plateau_detector<>({0.5, 4, -1.0}), invalid_parameter);
  plateau_detector<> d;
  d.add(1.0, 2.0);
  CHECK_THROWS_AS(d.add(0.5, 2.0), invalid_parameter);           // x went back
  CHECK_THROWS_AS(d.add(2.0, std::nan("")), invalid_parameter);  // a NaN sample
}
