// distributed_fluid (mpi/distributed_fluid.hpp) against the serial lattice_fluid, run under mpiexec
// with 1, 2, 3 and 4 ranks (tests/unit/mpi/CMakeLists.txt): the populations after the same steps
// from the same start must be the serial ones bit for bit on every rank count, with walls (moving,
// duct edges), a body force, BGK and TRT, D2Q9 and D3Q19; the sums over ranks (mass, wall force)
// agree with the serial sums to round-off.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>
#include <mpi.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <map>
#include <mrfluid/core/parallel.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/trt.hpp>
#include <mrfluid/mpi/distributed_fluid.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "mpi_testing.hpp"

namespace {

using mrfluid::testing::capture;
using mrfluid::testing::world_rank;

/// A smooth non-uniform start (density and velocity waves), the same function of the global node.
template <int D>
mrfluid::node_state<D, double> start(const std::array<std::size_t, D>& x,
                                     const std::array<std::size_t, D>& n) {
  const double k = 2 * std::numbers::pi;
  mrfluid::node_state<D, double> s{1.0, {}};
  double phase = 0;
  for (std::size_t a = 0; a < std::size_t(D); ++a) phase += k * double(x[a]) / double(n[a]) * double(a + 1);
  s.rho = 1.0 + 0.01 * std::sin(phase);
  s.u[0] = 0.02 * std::cos(phase);
  s.u[1] = 0.01 * std::sin(2 * phase);
  return s;
}

/// The serial and distributed runs of the same params for `steps` steps; checks the populations
/// bit for bit on rank 0 and the summed quantities on every rank.
template <class L, class Collision>
void compare_with_serial(const typename mrfluid::lattice_fluid<L, Collision>::params& p, std::size_t steps) {
  constexpr int D = L::d;
  using serial_fluid = mrfluid::lattice_fluid<L, Collision>;
  serial_fluid serial(p);
  serial.initialize([&](const auto& x) { return start<D>(x, p.extent); });
  serial.run(steps);
  mrfluid::distributed_fluid<L, Collision> fluid(MPI_COMM_WORLD, p);
  fluid.initialize([&](const auto& x) { return start<D>(x, p.extent); });
  fluid.run(steps);
  const std::vector<double> all = fluid.gather_populations();
  if (world_rank() == 0) {
    capture c;
    serial.save(c, "");
    const std::vector<double>& expected = c.doubles.at("populations");
    REQUIRE(all.size() == expected.size());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < all.size(); ++k) differing += all[k] != expected[k];
    CHECK(differing == 0);  // bit for bit: the same operations on the same values
  }
  // Sums over ranks in another order: relative 1e-13 is ~500 ulp, far above the reordering of a
  // few thousand positive terms (each adds at most ~1 ulp of the total) and far below any real error.
  CHECK(fluid.total_mass() == doctest::Approx(serial.total_mass()).epsilon(1e-13));
  for (std::size_t a = 1; a < std::size_t(D); ++a) {
    if (!p.boundary[a].walls) continue;
    for (std::size_t side = 0; side < 2; ++side) {
      const auto fs = serial.wall_force(a, side), fd = fluid.wall_force(a, side);
      double scale = 0;
      for (std::size_t b = 0; b < std::size_t(D); ++b) scale = std::max(scale, std::abs(fs[b]));
      // the momentum exchange sums the face's populations (~1 each, hundreds of links) and takes
      // a difference of order 1e-3 of them: 1e-10 of the largest component is ~1e-8 relative to the
      // sum's terms' round-off bound, and 1e-6 of a typical force here
      for (std::size_t b = 0; b < std::size_t(D); ++b)
        CHECK(std::abs(fd[b] - fs[b]) <= 1e-10 * scale + 1e-15);
    }
  }
}

}  // namespace

TEST_CASE("distributed_fluid: D2Q9 BGK, moving walls and a body force, equals the serial fluid bit for bit") {
  mrfluid::lattice_fluid<mrfluid::D2Q9>::params p;
  p.extent = {23, 17};
  p.tau = 0.8;
  p.body_force = {2e-6, -1e-6};
  p.boundary[1].walls = true;
  p.boundary[1].lower_velocity = {-0.02, 0.0};
  p.boundary[1].upper_velocity = {0.05, 0.0};
  compare_with_serial<mrfluid::D2Q9, mrfluid::bgk>(p, 60);
}

TEST_CASE("distributed_fluid: D2Q9 TRT, periodic, equals the serial fluid bit for bit") {
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::trt>::params p;
  // large enough for blocks of more than 2 x 4096 nodes on 2 ranks: the rows of a block then go on
  // two threads when the test runs with OMP_NUM_THREADS=2 (unit_mpi_2t)
  p.extent = {128, 160};
  p.tau = 0.62;
  compare_with_serial<mrfluid::D2Q9, mrfluid::trt>(p, 30);
}

TEST_CASE("distributed_fluid: D3Q19 BGK, a moving wall pair on z, equals the serial fluid bit for bit") {
  mrfluid::lattice_fluid<mrfluid::D3Q19>::params p;
  p.extent = {9, 8, 7};
  p.tau = 0.7;
  p.boundary[2].walls = true;
  p.boundary[2].upper_velocity = {0.03, 0.01, 0.0};
  compare_with_serial<mrfluid::D3Q19, mrfluid::bgk>(p, 25);
}

TEST_CASE("distributed_fluid: D3Q19 TRT, a duct (walls on y and z: edge links), equals the serial fluid") {
  mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::trt>::params p;
  p.extent = {8, 7, 6};
  p.tau = 0.9;
  p.body_force = {1e-5, 0.0, 0.0};
  p.boundary[1].walls = true;
  p.boundary[2].walls = true;
  p.boundary[2].upper_velocity = {0.02, 0.0, 0.0};
  compare_with_serial<mrfluid::D3Q19, mrfluid::trt>(p, 20);
}

TEST_CASE("distributed_fluid: an unstable run stops on every rank with the serial step and node") {
  mrfluid::lattice_fluid<mrfluid::D2Q9>::params p;
  p.extent = {16, 12};
  p.tau = 0.5001;  // nu = 3e-5 with flows at Ma ~ 0.6, driven on: BGK cannot hold it, the density runs off
  p.check_interval = 5;
  p.body_force = {2e-3, 0.0};
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.17, 0.0};
  const auto init = [&](const auto& x) {
    mrfluid::node_state<2, double> s{
        1.0, {0.3 * std::sin(0.9 * double(x[1])), 0.2 * std::cos(0.8 * double(x[0]))}};
    return s;
  };
  mrfluid::lattice_fluid<mrfluid::D2Q9> serial(p);
  serial.initialize(init);
  std::size_t serial_step = 0;
  try {
    serial.run(5000);
  } catch (const mrfluid::instability_error& e) {
    serial_step = e.step();
  }
  REQUIRE(serial_step > 0);
  mrfluid::distributed_fluid<mrfluid::D2Q9> fluid(MPI_COMM_WORLD, p);
  fluid.initialize(init);
  std::size_t step = 0;
  std::string message;
  try {
    fluid.run(5000);
  } catch (const mrfluid::instability_error& e) {
    step = e.step();
    message = e.what();
  }
  CHECK(step == serial_step);  // every rank throws (none waits in a halo exchange), at the same step
  CHECK(message.find("distributed_fluid: density rho") != std::string::npos);
}

TEST_CASE("distributed_fluid: a bad start on one block is refused on every rank") {
  mrfluid::lattice_fluid<mrfluid::D2Q9>::params p;
  p.extent = {16, 12};
  mrfluid::distributed_fluid<mrfluid::D2Q9> fluid(MPI_COMM_WORLD, p);
  // only the node (15, 11) is bad: every rank throws invalid_parameter naming the parameter (the
  // others also name the rank that holds the node)
  const auto bad = [](const std::array<std::size_t, 2>& x) {
    return mrfluid::node_state<2, double>{x[0] == 15 && x[1] == 11 ? -1.0 : 1.0, {0.0, 0.0}};
  };
  try {
    fluid.initialize(bad);
    CHECK(false);  // must not get here
  } catch (const mrfluid::invalid_parameter& e) {
    CHECK(e.parameter() == "initial density");
    CHECK(std::string(e.what()).find("must be positive") != std::string::npos);
  }
  fluid.step();  // every rank is still in step: no collective is left hanging
  CHECK(fluid.steps_done() == 1);
}

TEST_CASE("distributed_fluid: a rank grid that does not hold the ranks is refused, naming it") {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  mrfluid::lattice_fluid<mrfluid::D2Q9>::params p;
  p.extent = {16, 12};
  const std::array<std::size_t, 2> grid{std::size_t(size) + 1, 1};
  CHECK_THROWS_WITH_AS((mrfluid::distributed_fluid<mrfluid::D2Q9>(MPI_COMM_WORLD, p, {}, grid)),
                       doctest::Contains("ranks"), mrfluid::invalid_parameter);
}

TEST_CASE("distributed_fluid: a checkpoint restarts bit for bit on another rank count and grid") {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  using fluid_t = mrfluid::distributed_fluid<mrfluid::D2Q9, mrfluid::trt>;
  fluid_t::params p;
  p.extent = {21, 13};
  p.tau = 0.7;
  p.body_force = {1e-5, 0.0};
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.04, 0.0};
  // one file set per ctest run (the runs go side by side): the rank and thread counts name it
  const std::string path = "distributed_fluid_np" + std::to_string(size) + "_t" +
                           std::to_string(mrfluid::thread_count()) + ".ckpt";
  fluid_t fluid(MPI_COMM_WORLD, p);
  fluid.initialize([&](const auto& x) { return start<2>(x, p.extent); });
  fluid.run(17);
  fluid.save(path);
  fluid.run(13);
  const std::vector<double> reference = fluid.gather_populations();
  const auto reference_wall = fluid.wall_force(1, 1);

  // the same ranks with the grid turned (all along y), then rank 0 alone
  {
    fluid_t again(MPI_COMM_WORLD, p, {}, {1, std::size_t(size)});
    again.load(path);
    CHECK(again.steps_done() == 17);
    again.run(13);
    const std::vector<double> f = again.gather_populations();
    if (world_rank() == 0) CHECK(f == reference);
    // another grid adds the wall's links in another order: round-off only (see compare_with_serial)
    for (std::size_t b = 0; b < 2; ++b)
      CHECK(again.wall_force(1, 1)[b] == doctest::Approx(reference_wall[b]).epsilon(1e-10));
  }
  MPI_Comm alone = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, world_rank() == 0 ? 0 : MPI_UNDEFINED, 0, &alone);
  if (alone != MPI_COMM_NULL) {
    fluid_t single(alone, p);
    single.load(path);
    single.run(13);
    CHECK(single.gather_populations() == reference);
    MPI_Comm_free(&alone);
  }

  // a checkpoint of another extent is refused on every rank, and the fluid is left as it was
  fluid_t::params q = p;
  q.extent = {22, 13};
  fluid_t other(MPI_COMM_WORLD, q);
  const double mass = other.total_mass();
  CHECK_THROWS_WITH_AS(other.load(path), doctest::Contains("checkpoint extent"), mrfluid::invalid_parameter);
  CHECK(other.total_mass() == mass);
  CHECK(other.steps_done() == 0);
  MPI_Barrier(MPI_COMM_WORLD);
  if (world_rank() == 0) {
    std::remove(path.c_str());
    for (int r = 0; r < size; ++r) std::remove((path + ".block" + std::to_string(r)).c_str());
  }
}

int main(int argc, char** argv) {
  int provided = 0;  // the library's threads call no MPI: funneled is enough
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  doctest::Context context(argc, argv);
  if (world_rank() != 0) context.setOption("out", "/dev/null");  // one report, from rank 0
  int failed = context.run();
  // every rank's verdict: a check that failed on rank 2 fails the program too
  int any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
