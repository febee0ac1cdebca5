// Issue 16, core: overflow-checked sizes, and unit conversions whose derived scales (dt, units)
// underflow, overflow or are NaN, each refused naming the user's parameter.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <limits>

#include <mrfluid/core/sizes.hpp>
#include <mrfluid/core/units.hpp>

TEST_CASE("sizes: products of extents are overflow-checked, allocations bounded by the machine") {
  constexpr std::size_t big = std::numeric_limits<std::size_t>::max() / 3;
  CHECK(mrfluid::checked_product(std::array<std::size_t, 3>{2, 3, 4}, "extent") == 24);
  CHECK_THROWS_WITH_AS((void)mrfluid::checked_product(std::array<std::size_t, 2>{big, 4}, "extent"),
                       doctest::Contains("invalid extent = ("), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::checked_product(std::array<int, 2>{-1, 4}, "n"),
                       doctest::Contains("n = (-1, 4)"), mrfluid::invalid_parameter);
  CHECK(mrfluid::require_allocation(10, 8, "count", 10) == 80);
  CHECK_THROWS_WITH_AS((void)mrfluid::require_allocation(big, 8, "count", big),
                       doctest::Contains("overflows"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::require_allocation(std::size_t(1) << 60, 8, "count", 1),
                       doctest::Contains("bytes"), mrfluid::invalid_parameter);
  CHECK(mrfluid::max_allocation_bytes() > 0);
}

TEST_CASE("bad input, units: a time step that underflows, overflows or is NaN is refused") {
  // each input is positive and finite, but dt = (tau - 1/2) h^2 / (3 nu) underflows to 0
  CHECK_THROWS_WITH_AS(mrfluid::unit_converter(1e-200, 0.8, 1e-6, 1000.0), doctest::Contains("time step dt"),
                       mrfluid::invalid_parameter);
  // ... or overflows to infinity
  CHECK_THROWS_WITH_AS(mrfluid::unit_converter(1e200, 0.8, 1e-6, 1000.0), doctest::Contains("time step dt"),
                       mrfluid::invalid_parameter);
  // the message names the inputs it comes from
  CHECK_THROWS_WITH_AS(mrfluid::unit_converter(1e-200, 0.8, 1e-6, 1000.0),
                       doctest::Contains("lattice_spacing = 1e-200"), mrfluid::invalid_parameter);
  // a finite dt but a force unit that overflows
  CHECK_THROWS_WITH_AS(mrfluid::unit_converter(1e60, 0.8, 1e120, 1e300), doctest::Contains("unit"),
                       mrfluid::invalid_parameter);
  // from_time_step: 3 nu dt / h^2 overflows, tau = inf; named as the time_step the user gave
  CHECK_THROWS_WITH_AS((void)mrfluid::unit_converter::from_time_step(1e-200, 1.0, 1e-6, 1000.0),
                       doctest::Contains("time_step = 1"), mrfluid::invalid_parameter);
  // ... or underflows, tau = 1/2 exactly
  CHECK_THROWS_WITH_AS((void)mrfluid::unit_converter::from_time_step(1.0, 1e-300, 1e-20, 1000.0),
                       doctest::Contains("time_step"), mrfluid::invalid_parameter);
  CHECK_THROWS_AS(mrfluid::unit_converter(1e-6, std::nan(""), 1e-6, 1000.0), mrfluid::invalid_parameter);
  // a sensible converter still works
  const mrfluid::unit_converter u(1e-6, 0.8, 1e-6, 1000.0);
  CHECK(u.time_step() == doctest::Approx(1e-7));
}
