// Issue 16, lbm: extents whose node count overflows or does not fit memory, unchecked
// coordinates, checkpoints of another lattice; each refused naming the user's parameter.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <mrfluid/coupling/solid_fraction.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/fluid.hpp>

namespace fs = std::filesystem;
using f2 = mrfluid::lattice_fluid<mrfluid::D2Q9>;
using f3 = mrfluid::lattice_fluid<mrfluid::D3Q19>;

TEST_CASE("bad input, lbm: a node count that overflows is refused before allocating, naming the extent") {
  f2::params p;
  p.extent = {std::numeric_limits<std::size_t>::max() / 2, 3};
  CHECK_THROWS_WITH_AS(f2{p}, doctest::Contains("invalid extent = ("), mrfluid::invalid_parameter);
  f3::params q;
  q.extent = {std::size_t(1) << 22, std::size_t(1) << 22, std::size_t(1) << 22};  // 2^66 nodes: wraps to 0
  CHECK_THROWS_WITH_AS(f3{q}, doctest::Contains("overflows"), mrfluid::invalid_parameter);
}

TEST_CASE("bad input, lbm: a lattice too large for the machine is refused with the bytes needed") {
  f2::params p;
  p.extent = {std::size_t(1) << 24, std::size_t(1) << 24};  // 2^48 nodes, 2 x 9 x 8 bytes each
  CHECK_THROWS_WITH_AS(f2{p}, doctest::Contains("extent"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(f2{p}, doctest::Contains("bytes"), mrfluid::invalid_parameter);
  // the coverage map of the coupling: the same for lattice_extent.n
  mrfluid::lattice_extent<3> lat{{1 << 30, 1 << 30, 1 << 30}, {true, true, true}};
  CHECK_THROWS_WITH_AS(mrfluid::solid_coverage<3>{lat}, doctest::Contains("lattice_extent.n"),
                       mrfluid::invalid_parameter);
  lat.n = {-4, 8, 8};
  CHECK_THROWS_WITH_AS(mrfluid::solid_coverage<3>{lat}, doctest::Contains("lattice_extent.n = -4"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("bad input, lbm: at() checks its coordinates, at_unchecked() does not") {
  f2::params p;
  p.extent = {8, 4};
  const f2 f(p);
  CHECK(f.at({7, 3}).rho == doctest::Approx(1.0));
  CHECK(f.at_unchecked({7, 3}).rho == f.at({7, 3}).rho);
  CHECK_THROWS_WITH_AS((void)f.at({8, 0}), doctest::Contains("at: coordinate x = 8"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)f.at({0, 4}), doctest::Contains("at: coordinate y = 4"),
                       mrfluid::invalid_parameter);
  f3::params q;
  q.extent = {4, 4, 2};
  const f3 g(q);
  CHECK_THROWS_WITH_AS((void)g.at({0, 0, 2}), doctest::Contains("at: coordinate z = 2"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("bad input, lbm: a checkpoint of another lattice is refused and the fluid is unchanged") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_fluid_other.ckpt";
  f2::params p;
  p.extent = {6, 4};
  p.body_force = {1e-5, 0};
  f2 small(p);
  small.run(3);
  {
    mrfluid::checkpoint_writer w;
    small.save(w, "fluid.");
    w.write(path);
  }
  p.extent = {6, 5};
  f2 other(p);
  other.run(1);
  const double mass = other.total_mass();
  const mrfluid::checkpoint_reader r(path);
  CHECK_THROWS_WITH_AS(other.load(r, "fluid."), doctest::Contains("fluid.extent"),
                       mrfluid::invalid_parameter);
  CHECK(other.total_mass() == mass);
  CHECK(other.steps_done() == 1);
  // a populations section of another length (another prefix's extent forged to match) is refused
  {
    mrfluid::checkpoint_writer w;
    small.save(w, "a.");
    w.add("fluid.extent", std::vector<std::uint64_t>{6, 5});
    w.add_scalar("fluid.real_bytes", std::uint64_t{8});
    w.add_scalar("fluid.steps", std::uint64_t{3});
    w.add_scalar("fluid.swapped", std::uint8_t{1});
    w.add("fluid.populations", std::vector<double>(9 * 24, 1.0 / 9));
    w.add("fluid.wall_force", std::vector<double>(8, 0.0));
    w.write(path);
  }
  const mrfluid::checkpoint_reader r2(path);
  CHECK_THROWS_WITH_AS(other.load(r2, "fluid."), doctest::Contains("'fluid.populations' holds 216 values"),
                       mrfluid::io_error);
  CHECK(other.total_mass() == mass);
  fs::remove(path);
}
