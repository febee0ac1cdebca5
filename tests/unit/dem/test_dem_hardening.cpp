// Issue 16, dem: non-finite initial state, cell counts of extreme boxes, the contact search range
// reported in the user's terms, and restarts into a system of another particle count.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/io/checkpoint.hpp>

namespace fs = std::filesystem;
using v2 = Eigen::Vector2d;
using law_t = mrfluid::linear_spring_dashpot<>;
using sys_t = mrfluid::dem_system<2, law_t, mrfluid::velocity_verlet>;

namespace {
const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, false});
const law_t law({.stiffness = 10.0});
constexpr double qnan = std::numeric_limits<double>::quiet_NaN();
constexpr double pinf = std::numeric_limits<double>::infinity();

mrfluid::particle_set<2> particles(int n) {
  mrfluid::particle_set<2> p;
  for (int k = 0; k < n; ++k) p.add(v2(1 + 2 * k, 1), 0.5, 1.0);
  return p;
}
}  // namespace

TEST_CASE("bad input, dem: NaN or infinite positions and velocities are refused at initialisation") {
  mrfluid::particle_set<2> p;
  CHECK_THROWS_WITH_AS(p.add(v2(qnan, 1), 0.5, 1.0), doctest::Contains("position[0]"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(p.add(v2(1, 1), pinf, 1.0), doctest::Contains("radius[0]"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(p.add(v2(1, 1), 0.5, pinf), doctest::Contains("density[0]"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(p.add_with_mass(v2(1, 1), 0.5, 1.0, v2(pinf, 0)), doctest::Contains("velocity[0]"),
                       mrfluid::invalid_parameter);
  CHECK(p.empty());  // nothing was added by a refused call
  auto q = particles(3);
  q.velocity[1] = v2(0, qnan);
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("velocity[1]"), mrfluid::invalid_parameter);
  q = particles(3);
  q.omega[2] = pinf;
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("omega[2]"), mrfluid::invalid_parameter);
  q = particles(3);
  q.moment[0] = v2(qnan, 0);
  CHECK_THROWS_WITH_AS(sys_t(q, box, law), doctest::Contains("moment[0]"), mrfluid::invalid_parameter);
}

TEST_CASE("bad input, dem: the contact search range is reported as radius and skin, not cell_list.range") {
  const mrfluid::periodic_box<2> small(v2(0, 0), v2(3, 10), {true, false});
  mrfluid::particle_set<2> p;
  p.add(v2(0.5, 1), 0.7, 1.0);
  CHECK_THROWS_WITH_AS(sys_t(p, small, law), doctest::Contains("R_max"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(sys_t(p, small, law), doctest::Contains("skin_fraction"), mrfluid::invalid_parameter);
  try {
    sys_t s(p, small, law);
  } catch (const mrfluid::invalid_parameter& e) {
    CHECK(std::string(e.what()).find("cell_list") == std::string::npos);
  }
}

TEST_CASE("cell list: an elongated box with a tiny range keeps the cell count bounded (no int overflow)") {
  // L / range = 1e12 along x, 1 along y: the cell count of x alone would overflow an int
  const mrfluid::periodic_box<2> thin(v2(0, 0), v2(1e6, 1e-6), {false, false});
  mrfluid::cell_list<2> cells(thin, 1e-6);
  std::vector<v2> x = {v2(0, 0), v2(5e-7, 0), v2(9e5, 5e-7)};
  const auto pairs = cells.find_pairs(x);
  CHECK(pairs.size() == 1);
  CHECK(double(cells.cells()[0]) * double(cells.cells()[1]) <= 64.0);
}

TEST_CASE("bad input, dem: a restart into a system of another particle count is refused, unchanged") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_dem_other.ckpt";
  sys_t three(particles(3), box, law);
  three.step(1e-3);
  {
    mrfluid::checkpoint_writer w;
    three.save(w, "dem.");
    w.write(path);
  }
  sys_t two(particles(2), box, law);
  two.step(1e-3), two.step(1e-3);
  const auto x0 = two.particles().position;
  const mrfluid::checkpoint_reader r(path);
  CHECK_THROWS_WITH_AS(two.load(r, "dem."), doctest::Contains("dem.particles (count)"),
                       mrfluid::invalid_parameter);
  CHECK(two.particles().size() == 2);
  CHECK(two.particles().position == x0);
  CHECK(two.steps() == 2);
  // a neighbour pair pointing past the particles (forged file) is refused before it is used
  {
    mrfluid::checkpoint_writer w;
    three.save(w, "a.");
    mrfluid::particle_set<2> q = three.particles();
    q.save(w, "dem.particles.");
    for (const char* s : {"walls.point", "walls.velocity", "walls.force"})
      w.add(std::string("dem.") + s, std::vector<v2>{});
    w.add("dem.neighbours.pairs", std::vector<std::uint32_t>{0, 7});
    w.add("dem.neighbours.reference", q.position);
    w.add_scalar("dem.neighbours.valid", std::uint8_t{1});
    w.add_scalar("dem.neighbours.rebuilds", std::uint64_t{1});
    w.add_scalar("dem.steps", std::uint64_t{1});
    w.add_scalar("dem.time", 1e-3);
    w.add_scalar("dem.reference_energy", 0.0);
    w.add_scalar("dem.forces_ready", std::uint8_t{1});
    w.write(path);
  }
  const mrfluid::checkpoint_reader forged(path);
  sys_t other(particles(3), box, law);
  CHECK_THROWS_WITH_AS(other.load(forged, "dem."), doctest::Contains("dem.neighbours.pairs[0]"),
                       mrfluid::invalid_parameter);
  CHECK(other.steps() == 0);
  fs::remove(path);
}
