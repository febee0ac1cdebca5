#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <mrfluid/coupling/solid_fraction.hpp>
#include <numbers>
#include <random>

using mrfluid::disc_rectangle_area;
using vec2 = Eigen::Vector2d;
using vec3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

namespace {
// Area of the circular cap beyond a chord at distance d from the centre.
double cap_area(double r, double d) { return r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d); }
// Volume of the spherical cap of height hc.
double cap_volume(double r, double hc) { return pi * hc * hc * (3 * r - hc) / 3; }

// Independent check: midpoint rule on n x n sub-cells (error O(1/n^1.5) from the boundary).
double brute_area(double cx, double cy, double r, double x0, double y0, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = x0 + (i + 0.5) / n - cx, y = y0 + (j + 0.5) / n - cy;
      if (x * x + y * y < r * r) s += 1;
    }
  }
  return s / (double(n) * n);
}
}  // namespace

TEST_CASE("disc_rectangle_area: cells fully inside, outside, and the disc centred in a cell") {
  CHECK(disc_rectangle_area(0.0, 0.0, 5.0, 1.0, 2.0, 1.0, 2.0) == 1.0);
  CHECK(disc_rectangle_area(0.0, 0.0, 5.0, 4.0, 5.0, 4.0, 5.0) == 0.0);
  CHECK(disc_rectangle_area(0.0, 0.0, 5.0, 3.0, 4.0, 4.0, 5.0) == 0.0);  // corner (3,4) exactly on the circle
  // Centred in the unit cell: a small disc lies inside, a large one covers it.
  CHECK(disc_rectangle_area(0.5, 0.5, 0.3, 0.0, 1.0, 0.0, 1.0) == doctest::Approx(pi * 0.09).epsilon(1e-14));
  CHECK(disc_rectangle_area(0.5, 0.5, 0.5, 0.0, 1.0, 0.0, 1.0) == doctest::Approx(pi / 4).epsilon(1e-14));
  CHECK(disc_rectangle_area(0.5, 0.5, std::sqrt(0.5), 0.0, 1.0, 0.0, 1.0) ==
        doctest::Approx(1.0).epsilon(1e-14));
  for (const double r : {0.55, 0.6, 0.65, 0.7}) {
    const double expected = pi * r * r - 4 * cap_area(r, 0.5);  // four caps cut off by the edges
    CHECK(disc_rectangle_area(0.5, 0.5, r, 0.0, 1.0, 0.0, 1.0) == doctest::Approx(expected).epsilon(1e-13));
  }
}

TEST_CASE("disc_rectangle_area: half-plane cuts and quadrants") {
  const double r = 2.7, cx = 0.3, cy = -1.1;
  for (const double d : {-2.6, -1.0, 0.0, 0.4, 1.9, 2.69}) {
    // The half-plane x < cx + d (a rectangle far larger than the disc otherwise).
    const double expected = d >= 0 ? pi * r * r - cap_area(r, d) : cap_area(r, -d);
    CHECK(disc_rectangle_area(cx, cy, r, -100.0, cx + d, -100.0, 100.0) ==
          doctest::Approx(expected).epsilon(1e-13));
    // The same cut along y.
    CHECK(disc_rectangle_area(cx, cy, r, -100.0, 100.0, cy + d, 100.0) ==
          doctest::Approx(d >= 0 ? cap_area(r, d) : pi * r * r - cap_area(r, -d)).epsilon(1e-13));
  }
  CHECK(disc_rectangle_area(cx, cy, r, cx, 50.0, cy, 50.0) == doctest::Approx(pi * r * r / 4).epsilon(1e-14));
  CHECK(disc_rectangle_area(cx, cy, r, -50.0, cx, cy, 50.0) ==
        doctest::Approx(pi * r * r / 4).epsilon(1e-14));
}

TEST_CASE("disc_rectangle_area: agrees with an independent sub-cell count in random boundary cells") {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int t = 0; t < 20; ++t) {
    const double r = 0.7 + 3 * u(gen), cx = u(gen), cy = u(gen);
    const double angle = 2 * pi * u(gen);
    // A cell whose corner lies near the circle, so that the circle crosses it.
    const double x0 = std::floor(cx + r * std::cos(angle)), y0 = std::floor(cy + r * std::sin(angle));
    const double exact = disc_rectangle_area(cx, cy, r, x0, x0 + 1, y0, y0 + 1);
    // 2000^2 midpoints: the count error is about (perimeter in the cell) / n^1.5 < 2e-5.
    CHECK(exact == doctest::Approx(brute_area(cx, cy, r, x0, y0, 2000)).scale(1).epsilon(3e-5));
  }
}

TEST_CASE("disc_rectangle_area: the covered areas of all cells sum to pi r^2 to round-off") {
  std::mt19937_64 gen(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const mrfluid::lattice_extent<2> lat{{40, 40}, {true, true}};
  double worst = 0;
  for (int t = 0; t < 200; ++t) {
    const double r = 0.7 + 7.3 * u(gen);
    const vec2 c(20 + u(gen), 20 + u(gen));
    double sum = 0;
    mrfluid::for_each_covered_cell<2, double>(lat, c, r, [&](auto, const vec2&, double g) { sum += g; });
    worst = std::max(worst, std::abs(sum / (pi * r * r) - 1));
  }
  MESSAGE("2D total area, worst relative error over 200 discs: " << worst);
  CHECK(worst < 1e-13);  // ~100 cells of O(1) each summed in double: a few ulps each
}

TEST_CASE("sphere_box_volume: analytic cases (empty, full, octant, caps)") {
  const vec3 c(0.2, -0.4, 0.7);
  const double r = 1.9;
  CHECK(mrfluid::sphere_box_volume(c, r, vec3(5, 5, 5), vec3(6, 6, 6)) == 0.0);
  CHECK(mrfluid::sphere_box_volume(c, r, vec3(0, 0, 0.5), vec3(0.5, 0.2, 1)) ==
        doctest::Approx(0.5 * 0.2 * 0.5));
  CHECK(mrfluid::sphere_box_volume(c, r, c, vec3(9, 9, 9)) ==
        doctest::Approx(pi * r * r * r / 6).epsilon(1e-12));
  for (const double d : {-1.5, -0.3, 0.0, 0.8, 1.85}) {
    const vec3 lo(-9, -9, -9), hi(9, 9, 9);
    vec3 cut = hi;
    cut[0] = c[0] + d;  // the half-space x < cx + d
    const double expected = d >= 0 ? 4 * pi * r * r * r / 3 - cap_volume(r, r - d) : cap_volume(r, r + d);
    // These boxes are far larger than a cell: the 8-point rule is good to ~5e-6 relative here,
    // and 24 points converge to round-off (~1e-11).
    CHECK(mrfluid::sphere_box_volume(c, r, lo, cut) == doctest::Approx(expected).epsilon(1e-5));
    CHECK(mrfluid::sphere_box_volume<24>(c, r, lo, cut) == doctest::Approx(expected).epsilon(1e-9));
    vec3 cutz = lo;
    cutz[2] = c[2] + d;  // the half-space z > cz + d
    const double ez = d >= 0 ? cap_volume(r, r - d) : 4 * pi * r * r * r / 3 - cap_volume(r, r + d);
    CHECK(mrfluid::sphere_box_volume(c, r, cutz, hi) == doctest::Approx(ez).epsilon(1e-5));
    CHECK(mrfluid::sphere_box_volume<24>(c, r, cutz, hi) == doctest::Approx(ez).epsilon(1e-9));
  }
}

TEST_CASE("sphere_box_volume: single-cell error of the default rule against a 48-point rule") {
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  int crossed = 0;
  for (int t = 0; t < 3000; ++t) {
    const double r = 0.7 + 7.3 * u(gen);
    const vec3 c(u(gen), u(gen), u(gen));
    const double th = std::acos(2 * u(gen) - 1), ph = 2 * pi * u(gen);
    const vec3 p = c + r * vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    const vec3 lo(std::floor(p[0]), std::floor(p[1]), std::floor(p[2])), hi = lo + vec3(1, 1, 1);
    const double v8 = mrfluid::sphere_box_volume(c, r, lo, hi);
    const double v48 = mrfluid::sphere_box_volume<48>(c, r, lo, hi);
    if (v48 > 0 && v48 < 1) ++crossed;
    worst = std::max(worst, std::abs(v8 - v48));
  }
  MESSAGE("3D single boundary cell, default (8-point) rule, worst |error| / cell volume: "
          << worst << " over " << crossed << " cells");
  CHECK(crossed > 2500);
  CHECK(worst < 2e-6);  // measured 1.0e-6 over 20000 cells; see solid_fraction.hpp
  // The 48-point reference itself against an independent midpoint count (200^3 points).
  const vec3 c(0.31, 0.77, 0.52);
  const double r = 2.3;
  const vec3 lo(1, 1, 2);
  long count = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const vec3 q = lo + vec3(i + 0.5, j + 0.5, k + 0.5) / n - c;
        count += q.squaredNorm() < r * r ? 1 : 0;
      }
    }
  }
  const double brute = double(count) / (double(n) * n * n);
  CHECK(brute > 0.05);
  CHECK(brute < 0.95);
  CHECK(mrfluid::sphere_box_volume<48>(c, r, lo, (lo.array() + 1).matrix().eval()) ==
        doctest::Approx(brute).scale(1).epsilon(2e-4));  // count error ~ area / n^2
}

TEST_CASE("sphere_box_volume: the covered volumes of all cells sum to 4/3 pi r^3") {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const mrfluid::lattice_extent<3> lat{{24, 24, 24}, {true, true, true}};
  double worst = 0;
  for (int t = 0; t < 30; ++t) {
    const double r = 0.7 + 7.3 * u(gen);
    const vec3 c(12 + u(gen), 12 + u(gen), 12 + u(gen));
    double sum = 0;
    mrfluid::for_each_covered_cell<3, double>(lat, c, r, [&](auto, const vec3&, double g) { sum += g; });
    worst = std::max(worst, std::abs(sum / (4 * pi * r * r * r / 3) - 1));
  }
  MESSAGE("3D total volume, worst relative error over 30 spheres: " << worst);
  CHECK(worst < 3e-7);  // measured 1.0e-7: per-cell errors of 1e-6 partly cancel over the shell
}

TEST_CASE("for_each_covered_cell: periodic wrapping, walls and offsets") {
  const mrfluid::lattice_extent<2> lat{{20, 12}, {true, false}};
  const double r = 3.2;
  // Across the periodic x edge: the total is still pi r^2, every cell index is folded.
  const vec2 c(0.3, 6.0);
  double sum = 0;
  bool folded = true, near = true;
  mrfluid::for_each_covered_cell<2, double>(
      lat, c, r, [&](const std::array<int, 2>& n, const vec2& off, double g) {
        sum += g;
        folded = folded && n[0] >= 0 && n[0] < 20 && n[1] >= 0 && n[1] < 12;
        near = near && off.norm() < r + std::sqrt(0.5) + 1e-12;
        // The offset is the node position (n + 1/2, in the image nearest the centre) minus the centre.
        const double nx = n[0] + 0.5 - c[0];
        near = near && std::abs(nx - 20 * std::round((nx - off[0]) / 20) - off[0]) < 1e-12;
      });
  CHECK(folded);
  CHECK(near);
  CHECK(sum == doctest::Approx(pi * r * r).epsilon(1e-13));
  // Centre on the walled y = 0 edge: only the half inside the lattice is counted.
  sum = 0;
  mrfluid::for_each_covered_cell<2, double>(lat, vec2(10.5, 0.0), r,
                                            [&](auto, const vec2&, double g) { sum += g; });
  CHECK(sum == doctest::Approx(pi * r * r / 2).epsilon(1e-13));
  // A particle too large for the periodic axis is rejected.
  const auto too_large = [&] {
    mrfluid::for_each_covered_cell<2, double>(lat, vec2(10, 6), 9.5, [](auto, const vec2&, double) {});
  };
  CHECK_THROWS_AS(too_large(), mrfluid::invalid_parameter);
  // A non-finite position (a blown-up run) is rejected, not converted to an integer.
  const auto not_finite = [&] {
    mrfluid::for_each_covered_cell<2, double>(lat, vec2(std::nan(""), 6), 1.0,
                                              [](auto, const vec2&, double) {});
  };
  CHECK_THROWS_WITH_AS(not_finite(), doctest::Contains("particle position"), mrfluid::invalid_parameter);
}

TEST_CASE("for_each_covered_cell: the per-line 2D path equals the per-cell fractions bit for bit") {
  // In 2D the corner terms are tabulated per column and row of the particle's bounding box; the
  // result must be exactly cell_solid_fraction of each cell (same operations, same order), across
  // periodic edges. Radii up to 6 take the tabulated path; radii of 32-34 exceed
  // max_corner_lines (bounding boxes of 66+ lines) and take the per-cell fallback.
  static_assert(mrfluid::max_corner_lines == 64, "the fallback radii below assume 64 lines");
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const mrfluid::lattice_extent<2> small{{40, 36}, {true, true}}, large{{80, 72}, {true, true}};
  std::size_t cells = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const bool fallback = trial >= 190;
    const double r = fallback ? 32.0 + 2.0 * u(rng) : 0.3 + 6.0 * u(rng);
    const auto& lat = fallback ? large : small;
    const Eigen::Vector2d x(lat.n[0] * u(rng), lat.n[1] * u(rng));
    mrfluid::for_each_covered_cell<2, double>(
        lat, x, r, [&](const std::array<int, 2>&, const Eigen::Vector2d& off, double g) {
          const Eigen::Vector2d corner(std::round(x[0] + off[0] - 0.5), std::round(x[1] + off[1] - 0.5));
          REQUIRE(g == mrfluid::cell_solid_fraction<2, double>(x, r, corner));
          ++cells;
        });
  }
  CHECK(cells > 5000);
}

TEST_CASE("solid_coverage: particles sharing cells (contact) have fractions capped at one, shared") {
  const mrfluid::lattice_extent<2> lat{{30, 30}, {true, true}};
  mrfluid::solid_coverage<2> cov(lat);
  // Two overlapping discs (an overlap of 0.6 lattice units, as in a stiff contact) and a far one.
  const std::vector<vec2> x{vec2(12.2, 15.1), vec2(17.8, 15.4), vec2(4.0, 4.0)};
  const std::vector<double> r{3.2, 3.2, 1.5};
  const std::vector<vec2> v{vec2(0.01, 0), vec2(-0.01, 0.002), vec2(0, 0)};
  const std::vector<double> w{0.001, -0.002, 0.0};
  cov.build(x, r, v, w);
  int shared = 0;
  bool capped = true, shares_ok = true;
  double total = 0;
  for (std::size_t node = 0; node < lat.nodes(); ++node) {
    const auto h = cov.head(node);
    if (h == cov.none) continue;
    const double g = cov.gamma(node);
    total += g;
    capped = capped && g <= 1 + 1e-15;
    const auto& e = cov.entries()[static_cast<std::size_t>(h)];
    if (e.next != cov.none) {
      ++shared;
      // Shares are proportional to the raw fractions: check against a direct evaluation.
      const auto& e2 = cov.entries()[static_cast<std::size_t>(e.next)];
      const int i = static_cast<int>(node % 30), j = static_cast<int>(node / 30);
      const vec2 corner(i, j);
      const double g1 =
          mrfluid::cell_solid_fraction<2, double>(x[static_cast<std::size_t>(e.particle)], 3.2, corner);
      const double g2 =
          mrfluid::cell_solid_fraction<2, double>(x[static_cast<std::size_t>(e2.particle)], 3.2, corner);
      const double scale = std::max(1.0, g1 + g2);
      shares_ok =
          shares_ok && std::abs(e.gamma - g1 / scale) < 1e-14 && std::abs(e2.gamma - g2 / scale) < 1e-14;
    }
  }
  CHECK(shared > 0);
  CHECK(capped);
  CHECK(shares_ok);
  // The overlap lens is counted once: total = union area of the two discs plus the third.
  const double d = (x[1] - x[0]).norm();
  const double lens = 2 * (3.2 * 3.2 * std::acos(d / 6.4) - d / 2 * std::sqrt(3.2 * 3.2 - d * d / 4));
  // The cap per cell loses only what lies in cells covered > 1; the union area is a lower bound
  // reached where shared cells are full. Bound: union <= total <= sum of areas.
  CHECK(total >= 2 * pi * 3.2 * 3.2 - lens + pi * 1.5 * 1.5 - 1e-9);
  CHECK(total <= 2 * pi * 3.2 * 3.2 + pi * 1.5 * 1.5 + 1e-9);
  // Solid velocity at each node: V + omega x offset.
  bool vel = true;
  for (const auto& e : cov.entries()) {
    const auto p = static_cast<std::size_t>(e.particle);
    const vec2 expected = v[p] + w[p] * vec2(-e.offset[1], e.offset[0]);
    vel = vel && (e.velocity - expected).norm() < 1e-15;
  }
  CHECK(vel);
  // Rebuilding clears the previous map (only the touched heads).
  cov.build(std::vector<vec2>{vec2(4.0, 4.0)}, std::vector<double>{1.5}, std::vector<vec2>{vec2(0, 0)},
            std::vector<double>{0.0});
  double again = 0;
  for (std::size_t node = 0; node < lat.nodes(); ++node) again += cov.gamma(node);
  CHECK(again == doctest::Approx(pi * 1.5 * 1.5).epsilon(1e-13));
}
