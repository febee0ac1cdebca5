#include <doctest/doctest.h>

#include "roofline.hpp"

TEST_CASE("roofline: bandwidth is measured, bytes per LBM node update = 2 Q sizeof(Real)") {
  CHECK(mrfluid::bench::lbm_bytes_per_node<double>(9) == 144.0);
  CHECK(mrfluid::bench::lbm_bytes_per_node<float>(19) == 152.0);
  // A small array (8 MiB) keeps the test fast; the number is only checked to be plausible.
  const auto b = mrfluid::bench::measure_bandwidth(2, std::size_t(8) << 20);
  CHECK(b.array_bytes == std::size_t(8) << 20);
  CHECK(b.copy > 1e8);
  CHECK(b.update > 1e8);
  CHECK(b.best() == std::max(b.copy, b.update));
  CHECK(b.limit(144.0) == doctest::Approx(b.best() / 144.0));
  CHECK(mrfluid::bench::roofline_percent(b.limit(144.0) / 2, 144.0, b) == doctest::Approx(50.0));
}
