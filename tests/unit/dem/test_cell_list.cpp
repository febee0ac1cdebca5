// The cell list must return exactly the pair set of the O(N^2) search: random configurations
// (several seeds, area/volume fractions up to 40 %), points placed on the edges and corners of
// the box, every subset of periodic axes, contact and magnetic (4R) ranges, polydisperse radii.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/dem/verlet_list.hpp>

namespace {

template <int Dim>
using vec = Eigen::Matrix<double, Dim, 1>;

// n points uniformly in the box (overlaps allowed: the search is geometric), a radius r, plus
// points exactly on the lower faces, just below the upper faces and at every corner.
template <int Dim>
std::vector<vec<Dim>> random_points(const mrfluid::periodic_box<Dim>& box, std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<vec<Dim>> x;
  for (std::size_t k = 0; k < n; ++k) {
    vec<Dim> p;
    for (int a = 0; a < Dim; ++a) p[a] = box.lower()[a] + u(rng) * box.length()[a];
    x.push_back(p);
  }
  // corners: every combination of lower / just-below-upper along each axis
  for (int mask = 0; mask < (1 << Dim); ++mask) {
    vec<Dim> p;
    for (int a = 0; a < Dim; ++a) {
      p[a] = (mask >> a) & 1 ? std::nextafter(box.upper()[a], box.lower()[a]) : box.lower()[a];
    }
    x.push_back(p);
    // a companion slightly inside, so corner-to-corner images have partners at small range
    vec<Dim> q = p;
    for (int a = 0; a < Dim; ++a) q[a] += ((mask >> a) & 1 ? -1.0 : 1.0) * 0.1 * u(rng);
    x.push_back(q);
  }
  // edge midpoints / faces
  for (int a = 0; a < Dim; ++a) {
    vec<Dim> p = box.lower() + 0.5 * box.length();
    p[a] = box.lower()[a];
    x.push_back(p);
    p[a] = box.upper()[a] - 1e-12;
    x.push_back(p);
  }
  return x;
}

template <int Dim>
std::size_t check_equal(const mrfluid::periodic_box<Dim>& box, const std::vector<vec<Dim>>& x, double range) {
  mrfluid::cell_list<Dim> cells(box, range);
  auto found = cells.find_pairs(x);
  for (const auto& p : found) REQUIRE(p.i < p.j);
  std::sort(found.begin(), found.end());
  CHECK(std::adjacent_find(found.begin(), found.end()) == found.end());  // each pair once
  const auto reference = mrfluid::brute_force_pairs<Dim, double>(box, x, range);
  REQUIRE(found.size() == reference.size());
  CHECK(found == reference);
  return reference.size();
}

}  // namespace

TEST_CASE("cell_list: equals brute force in 2D, every periodic subset, fractions up to 40 %") {
  const double R = 1.0;
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    for (double phi : {0.05, 0.2, 0.4}) {
      for (int mask = 0; mask < 4; ++mask) {
        std::mt19937 rng(seed);
        const double Lx = 41.0, Ly = 29.5;  // not a multiple of the range: uneven cells
        const auto n = static_cast<std::size_t>(phi * Lx * Ly / (std::numbers::pi * R * R));
        const mrfluid::periodic_box<2> box(vec<2>(-3.0, 1.0), vec<2>(-3.0 + Lx, 1.0 + Ly),
                                           {(mask & 1) != 0, (mask & 2) != 0});
        const auto x = random_points(box, n, rng);
        CAPTURE(seed);
        CAPTURE(phi);
        CAPTURE(mask);
        CHECK(check_equal(box, x, 2.0 * R) > 0);  // contact range
        check_equal(box, x, 2.0 * R + 0.3);       // with a Verlet skin
        check_equal(box, x, 4.0 * R);             // the magnetic cutoff r_c = 4R
      }
    }
  }
}

TEST_CASE("cell_list: equals brute force in 3D, every periodic subset, fractions up to 40 %") {
  const double R = 1.0;
  for (unsigned seed : {7u, 8u, 9u}) {
    for (double phi : {0.1, 0.4}) {
      for (int mask = 0; mask < 8; ++mask) {
        std::mt19937 rng(seed);
        const double L[3] = {13.0, 11.3, 9.0};
        const auto n =
            static_cast<std::size_t>(phi * L[0] * L[1] * L[2] / (4.0 / 3.0 * std::numbers::pi * R * R * R));
        const mrfluid::periodic_box<3> box(vec<3>(0, 0, 0), vec<3>(L[0], L[1], L[2]),
                                           {(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0});
        const auto x = random_points(box, n, rng);
        CAPTURE(seed);
        CAPTURE(phi);
        CAPTURE(mask);
        CHECK(check_equal(box, x, 2.0 * R) > 0);
        check_equal(box, x, 4.0 * R);
      }
    }
  }
}

TEST_CASE("cell_list: few cells per axis (range = L/2, 2 or 1 cells) still finds each pair once") {
  std::mt19937 rng(11);
  const mrfluid::periodic_box<2> box(vec<2>(0, 0), vec<2>(4.0, 6.0), {true, false});
  const auto x = random_points(box, 40, rng);
  check_equal(box, x, 2.0);  // exactly L_x/2: 2 cells along the periodic axis
  check_equal(box, x, 1.3);
  const mrfluid::periodic_box<3> box3(vec<3>(0, 0, 0), vec<3>(4.0, 4.0, 4.0), {true, true, true});
  std::mt19937 rng3(12);
  const auto x3 = random_points(box3, 60, rng3);
  check_equal(box3, x3, 2.0);
  check_equal(box3, x3, 1.5);
}

namespace {
// The search of a subset (every k-th point from `from`) on the whole set's grid (set_grid_points)
// must list exactly the whole search's pairs within the subset, in its order: what the distributed
// DEM's serial bits rest on (mpi/distributed_dem.hpp).
template <int Dim>
void check_subset_order(const mrfluid::periodic_box<Dim>& box, const std::vector<vec<Dim>>& x, double range,
                        std::size_t k, std::size_t from) {
  mrfluid::cell_list<Dim> whole(box, range);
  const auto all = whole.find_pairs(x);
  std::vector<vec<Dim>> sub;
  std::vector<std::uint32_t> index_in_sub(x.size(), std::numeric_limits<std::uint32_t>::max());
  for (std::size_t i = from; i < x.size(); i += k)
    index_in_sub[i] = std::uint32_t(sub.size()), sub.push_back(x[i]);
  std::vector<mrfluid::index_pair> expected;
  for (const auto& pr : all)
    if (index_in_sub[pr.i] != std::numeric_limits<std::uint32_t>::max() &&
        index_in_sub[pr.j] != std::numeric_limits<std::uint32_t>::max())
      expected.push_back({index_in_sub[pr.i], index_in_sub[pr.j]});
  mrfluid::cell_list<Dim> part(box, range);
  part.set_grid_points(x.size());
  const auto found = part.find_pairs(sub);
  REQUIRE(found.size() == expected.size());
  std::size_t differing = 0;
  for (std::size_t q = 0; q < found.size(); ++q)
    differing += found[q].i != expected[q].i || found[q].j != expected[q].j;
  CHECK(differing == 0);
  CHECK(part.cells() == whole.cells());  // the whole set's grid, not the subset's coarser one
}
}  // namespace

TEST_CASE(
    "cell_list: a subset on the whole set's grid (set_grid_points) lists the whole search's pairs in order") {
  std::mt19937 rng(21);
  const mrfluid::periodic_box<2> box(vec<2>(0, 0), vec<2>(30.0, 20.0), {true, false});
  const auto x = random_points(box, 500, rng);
  for (const double range : {0.8, 1.7, 10.0})  // many cells (shifted images), and 2 or 1 along x
    for (const std::size_t k : {2, 5}) check_subset_order(box, x, range, k, 1);
  const mrfluid::periodic_box<3> box3(vec<3>(0, 0, 0), vec<3>(8.0, 7.0, 6.0), {true, true, true});
  std::mt19937 rng3(22);
  const auto x3 = random_points(box3, 800, rng3);
  for (const double range : {0.6, 3.0}) check_subset_order(box3, x3, range, 3, 0);
}

TEST_CASE("cell_list: points outside a walled axis are binned at the edge, still exact") {
  std::mt19937 rng(5);
  const mrfluid::periodic_box<2> box(vec<2>(0, 0), vec<2>(20.0, 10.0), {true, false});
  auto x = random_points(box, 60, rng);
  x.push_back(vec<2>(3.0, -0.4));  // pressed into the bottom wall
  x.push_back(vec<2>(3.5, 0.5));
  x.push_back(vec<2>(19.9, 10.3));  // above the top wall, at the periodic edge
  x.push_back(vec<2>(0.2, 9.8));
  check_equal(box, x, 2.0);
}

TEST_CASE("cell_list: a tiny range in a large box does not allocate a cell per unit volume") {
  const mrfluid::periodic_box<3> box(vec<3>(0, 0, 0), vec<3>(1e4, 1e4, 1e4), {true, true, true});
  std::mt19937 rng(3);
  const auto x = random_points(box, 50, rng);
  mrfluid::cell_list<3> cells(box, 1e-3);
  const auto found = cells.find_pairs(x);
  const auto c = cells.cells();
  CHECK(static_cast<double>(c[0]) * c[1] * c[2] <= 200.0);
  auto sorted = found;
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == mrfluid::brute_force_pairs<3, double>(box, x, 1e-3));
}

TEST_CASE("cell_list: a range above half a periodic length is rejected, naming the value") {
  const mrfluid::periodic_box<2> box(vec<2>(0, 0), vec<2>(10.0, 3.0), {true, true});
  CHECK_THROWS_WITH_AS(mrfluid::cell_list<2>(box, 1.6), doctest::Contains("cell_list.range = 1.6"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_AS(mrfluid::cell_list<2>(box, 0.0), mrfluid::invalid_parameter);
  CHECK_THROWS_AS(mrfluid::cell_list<2>(box, std::nan("")), mrfluid::invalid_parameter);
  const mrfluid::periodic_box<2> walled(vec<2>(0, 0), vec<2>(10.0, 3.0), {true, false});
  CHECK_NOTHROW(mrfluid::cell_list<2>(walled, 2.5));  // a walled axis has no images: any range
}

TEST_CASE(
    "verlet_list::follow: the pairs a search of its own would keep, as long as the wider list is valid") {
  // A contact list (cutoff 2, skin 0.2) following a magnetic one (cutoff 4, skin 0.25) in a box
  // walled along y, the magnetic box fully periodic (the shear cell's case). Particles move in
  // small random steps; at every step, whatever the wider list decided, the followed list must
  // hold every pair closer than the contact cutoff (completeness), and right after each rebuild
  // exactly the pairs closer than 2 + 0.25 at the rebuild positions, in the wider list's order.
  const double L = 24.0;
  const mrfluid::periodic_box<2> walls(vec<2>(0, 0), vec<2>(L, L), {true, false});
  const mrfluid::periodic_box<2> periodic(vec<2>(0, 0), vec<2>(L, L), {true, true});
  std::mt19937 rng(5);
  auto x = random_points<2>(walls, 150, rng);
  mrfluid::verlet_list<2> wide(periodic, 4.0, 0.25), contacts(walls, 2.0, 0.2);
  REQUIRE(contacts.can_follow(wide));
  std::normal_distribution<double> step(0.0, 0.01);
  std::size_t refiltered = 0;
  for (int s = 0; s < 300; ++s) {
    for (auto& p : x) {
      p += vec<2>(step(rng), step(rng));
      p = walls.wrap(p);
      p[1] = std::clamp(p[1], 0.0, std::nextafter(L, 0.0));
    }
    const bool rebuilt = wide.update(x);
    const bool followed = contacts.follow(wide);
    CHECK(followed == (rebuilt || s == 0));  // re-filtered exactly on the wider list's rebuilds
    if (followed) {
      ++refiltered;
      std::vector<mrfluid::index_pair> expected;
      for (const auto& pr : wide.pairs())
        if (walls.minimum_image(x[pr.i], x[pr.j]).norm() < 2.25) expected.push_back(pr);
      REQUIRE(contacts.pairs() == expected);
    }
    auto have = contacts.pairs();
    std::sort(have.begin(), have.end());
    for (const auto& pr : mrfluid::brute_force_pairs<2, double>(walls, x, 2.0))
      REQUIRE(std::binary_search(have.begin(), have.end(), pr));
  }
  CHECK(refiltered >= 3);  // the motion forced several rebuilds
  CHECK(contacts.rebuilds() == refiltered);

  // a list cannot follow a narrower one, nor one in a less periodic box
  mrfluid::verlet_list<2> narrow(periodic, 1.5, 0.25), walled_wide(walls, 4.0, 0.25),
      periodic_contacts(periodic, 2.0, 0.2);
  CHECK_FALSE(contacts.can_follow(narrow));
  CHECK_FALSE(periodic_contacts.can_follow(walled_wide));
  CHECK(periodic_contacts.can_follow(wide));
  (void)narrow.update(x);
  CHECK_THROWS_AS(contacts.follow(narrow), mrfluid::invalid_parameter);
}

TEST_CASE(
    "cell_list::for_each_pair: d = minimum_image(x_i, x_j) and r2 = |d|^2, across every periodic edge") {
  // The shifted-image path (>= 3 cells on every periodic axis) and the minimum-image path (2
  // cells) give the displacement the pair functions use; it may differ from periodic_box's by the
  // rounding of one subtraction of a box length (a few ulp of L), never by an image.
  for (const double range : {2.5, 4.0}) {  // 4 and 2 cells per axis of the 10-long box
    const mrfluid::periodic_box<3> box(vec<3>(-5, 0, 0), vec<3>(5, 10, 10), {true, true, false});
    std::mt19937 rng(9);
    const auto x = random_points<3>(box, 300, rng);
    mrfluid::cell_list<3> cells(box, range);
    std::size_t visited = 0;
    const double tol = 8 * std::numeric_limits<double>::epsilon() * 10.0;
    cells.for_each_pair(x, [&](std::uint32_t i, std::uint32_t j, const vec<3>& d, double r2) {
      ++visited;
      REQUIRE(i < j);
      const vec<3> ref = box.minimum_image(x[i], x[j]);
      REQUIRE((d - ref).cwiseAbs().maxCoeff() <= tol);
      REQUIRE(r2 == d.squaredNorm());
    });
    CHECK(visited == mrfluid::brute_force_pairs<3, double>(box, x, range).size());
  }
}
