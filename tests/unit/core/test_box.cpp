#include <doctest/doctest.h>

#include <mrfluid/core/box.hpp>

using box2 = mrfluid::periodic_box<2>;
using vec2 = box2::vector;

TEST_CASE("periodic_box: minimum image folds only periodic axes") {
  const box2 box(vec2(0, 0), vec2(10, 4), {true, false});
  const vec2 d = box.minimum_image(vec2(0.5, 0.5), vec2(9.5, 3.5));
  CHECK(d.x() == doctest::Approx(-1.0));  // across the periodic x edge
  CHECK(d.y() == doctest::Approx(3.0));   // y is walled: no folding
}

TEST_CASE("periodic_box: wrap folds positions into [lower, upper)") {
  const box2 box(vec2(-1, 0), vec2(1, 2), {true, true});
  const vec2 w = box.wrap(vec2(1.25, -0.5));
  CHECK(w.x() == doctest::Approx(-0.75));
  CHECK(w.y() == doctest::Approx(1.5));
  const vec2 edge = box.wrap(vec2(1.0, 2.0));
  CHECK(edge.x() == doctest::Approx(-1.0));
  CHECK(edge.y() == doctest::Approx(0.0));
  CHECK(box.contains(w));
}

TEST_CASE("periodic_box: a non-positive length is rejected naming the axis") {
  CHECK_THROWS_WITH_AS(box2(vec2(0, 0), vec2(0, 1), {true, true}), doctest::Contains("box.length.x"),
                       mrfluid::invalid_parameter);
}
