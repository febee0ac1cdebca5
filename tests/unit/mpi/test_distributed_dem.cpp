// distributed_dem (mpi/distributed_dem.hpp) against the serial dem_system, run under mpiexec with
// 1, 2, 3 and 4 ranks (tests/unit/mpi/CMakeLists.txt): after the same steps from the same start the
// particles (positions, velocities, angular velocities, forces) and the walls' forces must be the
// serial ones bit for bit on every rank count, through neighbour-list rebuilds and migrations;
// checkpoints pass between the serial and the distributed system on any rank count.
#include <doctest/doctest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/magnetic/conjugate_gradient.hpp>
#include <mrfluid/magnetic/cutoff_tabulated.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/jacobi.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <mrfluid/mpi/distributed_dem.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mpi_testing.hpp"

namespace {

using mrfluid::testing::world_rank;
using mrfluid::testing::world_size;

/// Random sequential addition of n spheres (radii R and small_ratio R, alternating) in the box, with
/// random velocities of up to v_max along every axis: a gas that collides, crosses the blocks and
/// the periodic edges, and strikes the walls.
template <int Dim>
mrfluid::particle_set<Dim> gas(const mrfluid::periodic_box<Dim>& box, std::size_t n, double R, double v_max,
                               unsigned seed, double small_ratio = 0.7) {
  mrfluid::particle_set<Dim> p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (p.size() < n) {
    const double r = p.size() % 2 == 0 ? R : small_ratio * R;
    Eigen::Matrix<double, Dim, 1> x;
    for (int a = 0; a < Dim; ++a) {
      const double margin = box.periodic(a) ? 0.0 : R;  // off the walls
      x[a] = box.lower()[a] + margin + u(rng) * (box.length()[a] - 2 * margin);
    }
    bool free = true;
    for (std::size_t k = 0; k < p.size() && free; ++k)
      free = box.minimum_image(p.position[k], x).norm() >= r + p.radius[k];
    if (!free) continue;
    const std::size_t i = p.add(x, r, 7000.0);
    for (int a = 0; a < Dim; ++a) p.velocity[i][a] = v_max * (2 * u(rng) - 1);
    p.damping[i] = 0.02 * p.mass[i];  // a little drag, so that the seed's damped scheme is exercised
  }
  return p;
}

/// A triangular crystal slab of nx x ny spheres of radius R pressed to an overlap of 0.4 % of R
/// (six contacts each: the order of a force sum then shows in its bits), periodic along x, in a
/// box twice the slab's height (so the search cells outnumber the points: without the whole set's
/// grid a rank's search would choose a coarser one, and another pair order); drifting at `drift`
/// with random velocities of up to 0.02 m/s on top.
mrfluid::particle_set<2> crystal_slab(std::size_t nx, std::size_t ny, double R, const Eigen::Vector2d& drift,
                                      mrfluid::periodic_box<2>& box) {
  const double a = 2 * R * (1 - 0.002), h = a * std::sqrt(3.0) / 2;
  box = mrfluid::periodic_box<2>({0, 0}, {double(nx) * a, 2 * double(ny) * h}, {true, true});
  mrfluid::particle_set<2> p;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t row = 0; row < ny; ++row)
    for (std::size_t col = 0; col < nx; ++col) {
      const std::size_t i =
          p.add({(double(col) + (row % 2 == 0 ? 0.25 : 0.75)) * a, (double(row) + 0.5) * h}, R, 7000.0);
      p.velocity[i] = drift + 0.02 * Eigen::Vector2d(u(rng), u(rng));
    }
  return p;
}

/// How many entries of the two sets differ in any bit (positions, velocities, omegas, forces).
template <int Dim>
std::size_t differing(const mrfluid::particle_set<Dim>& a, const mrfluid::particle_set<Dim>& b) {
  std::size_t bad = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    bad += a.position[i] != b.position[i] || a.velocity[i] != b.velocity[i] || a.force[i] != b.force[i] ||
           a.omega[i] != b.omega[i];
  }
  return bad;
}

/// The serial and the distributed system, the same set-up, `steps` steps; the state bit for bit.
template <int Dim, class Law, class Integ>
void compare_with_serial(const mrfluid::periodic_box<Dim>& box, const mrfluid::particle_set<Dim>& start,
                         const Law& law, const std::vector<mrfluid::flat_wall<Dim>>& walls, std::size_t steps,
                         std::array<std::size_t, Dim> ranks = {}) {
  using serial_system = mrfluid::dem_system<Dim, Law, Integ>;
  serial_system serial(start, box, law, law, walls);
  mrfluid::distributed_dem<Dim, Law, Integ> dist(MPI_COMM_WORLD, start, box, law, law, walls, {}, {}, ranks);
  const double dt = serial.recommended_time_step();
  CHECK(dist.recommended_time_step() == dt);
  std::size_t owned = dist.owned().size(), total = 0;
  MPI_Allreduce(&owned, &total, 1, MPI_UNSIGNED_LONG, MPI_SUM, MPI_COMM_WORLD);
  CHECK(total == start.size());  // every particle has exactly one owner
  std::size_t contact_steps = 0;
  for (std::size_t s = 0; s < steps; ++s) serial.step(dt), dist.step(dt), contact_steps += serial.contacts();
  const auto all = dist.gather_particles();
  const auto dist_walls = dist.gather_wall_forces();
  CHECK(dist.rebuilds() == serial.neighbours().rebuilds());
  std::string grid;
  for (const std::size_t r : dist.rank_grid()) grid += (grid.empty() ? "" : " x ") + std::to_string(r);
  MESSAGE("ranks " << grid << ", rebuilds " << serial.neighbours().rebuilds()
                   << ", contacts summed over the steps " << contact_steps);
  // the scene is a test only if particles cross the blocks (rebuilds, migrations) and collide
  CHECK(serial.neighbours().rebuilds() > 10);
  CHECK(contact_steps > 5 * steps);
  CHECK(dist.contacts() == serial.contacts());
  // sums over ranks in another order: the kinetic energy of ~10^2 positive terms to 1e-13 (each
  // reordered addition moves it by at most an ulp of the total, ~1e-16 relative)
  CHECK(dist.kinetic_energy() == doctest::Approx(serial.kinetic_energy()).epsilon(1e-13));
  if (world_rank() == 0) {
    REQUIRE(all.size() == start.size());
    CHECK(differing(all, serial.particles()) == 0);
    for (std::size_t w = 0; w < walls.size(); ++w) CHECK(dist_walls[w].force == serial.walls()[w].force);
  }
}

/// A 2D gas pulled into chains by `magnet` (~280 contacts a step): the distributed DEM
/// against its serial counterpart, coupled_stepper without a fluid (contacts filtered from the
/// magnetic list, then the moments and the dipole forces over it), on this rank count and 2 x 2.
template <class Magnet>
void compare_chaining_with_serial(const Magnet& magnet, double small_ratio = 0.7) {
  using stepper_t = mrfluid::coupled_stepper<mrfluid::no_lattice<2>, mrfluid::no_collision, mrfluid::hertz<>,
                                             Magnet, mrfluid::central_difference, mrfluid::no_hydrodynamics>;
  const double R = 1e-4;
  const mrfluid::periodic_box<2> box({0, 0}, {60 * R, 40 * R}, {true, true});
  const auto start = gas<2>(box, 300, R, 0.02, 13, small_ratio);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.2});
  mrfluid::dem_system<2, mrfluid::hertz<>> probe(start, box, law);
  const double dt = probe.recommended_time_step();
  const auto run = [&](std::array<std::size_t, 2> ranks) {
    mrfluid::distributed_dem<2, mrfluid::hertz<>, mrfluid::central_difference, Magnet> dist(
        MPI_COMM_WORLD, start, box, law, law, {}, magnet, {}, {}, ranks);
    stepper_t reference(mrfluid::dem_system<2, mrfluid::hertz<>>(start, box, law), magnet, {}, dt);
    std::size_t contact_steps = 0;
    const std::size_t steps = 1500;
    for (std::size_t s = 0; s < steps; ++s) {
      reference.step(), dist.step(dt);
      contact_steps += reference.dem().contacts();
    }
    const auto all = dist.gather_particles();
    CHECK(dist.rebuilds() == reference.magnetism().pairs().rebuilds());
    CHECK(dist.magnetic_iterations() == reference.magnetism().iterations());  // every solve, the same sweeps
    MESSAGE("magnetic rebuilds " << reference.magnetism().pairs().rebuilds()
                                 << ", contacts summed over the steps " << contact_steps
                                 << ", solver iterations " << reference.magnetism().iterations());
    CHECK(reference.magnetism().pairs().rebuilds() > 10);
    CHECK(contact_steps > 20 * steps);  // chains: most spheres touch one or two others
    if (world_rank() == 0) {
      REQUIRE(all.size() == start.size());
      CHECK(differing(all, reference.particles()) == 0);
      std::size_t moments = 0;
      for (std::size_t i = 0; i < all.size(); ++i)
        moments += all.moment[i] != reference.particles().moment[i];
      CHECK(moments == 0);
    }
  };
  run({});
  if (world_size() == 4) run({2, 2});
}

/// The largest distance between the two sets' positions, in radii, and the largest moment
/// difference relative to the largest moment.
std::pair<double, double> largest_differences(const mrfluid::particle_set<2>& a,
                                              const mrfluid::particle_set<2>& b) {
  double dx = 0, dm = 0, m_max = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    dx = std::max(dx, (a.position[i] - b.position[i]).norm() / a.radius[i]);
    dm = std::max(dm, (a.moment[i] - b.moment[i]).norm());
    m_max = std::max(m_max, b.moment[i].norm());
  }
  return {dx, dm / m_max};
}

/// mu_r = 2000, H0 along y: strong enough to pull the gas into chains within the run.
mrfluid::magnetic_properties<2> chaining_field(double H0) {
  auto magnetics = mrfluid::magnetic_properties<2>::seed();
  magnetics.H0 = {0.0, H0};
  return magnetics;
}

}  // namespace

TEST_CASE(
    "distributed_dem: a 2D Hertz gas between a fixed and a moving wall equals the serial DEM bit for bit") {
  const double R = 1e-4;
  const mrfluid::periodic_box<2> box({0, 0}, {60 * R, 36 * R}, {true, false});
  const auto start = gas<2>(box, 400, R, 0.05, 7);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.1});
  const std::vector<mrfluid::flat_wall<2>> walls{
      mrfluid::flat_wall<2>::make({0, 0}, {0, 1}),
      mrfluid::flat_wall<2>::make({0, 36 * R}, {0, -1}, {0.02, 0})};
  compare_with_serial<2, mrfluid::hertz<>, mrfluid::central_difference>(box, start, law, walls, 1500);
  if (world_size() == 4)  // blocks with corners: ghosts from the diagonal neighbours too
    compare_with_serial<2, mrfluid::hertz<>, mrfluid::central_difference>(box, start, law, walls, 1500,
                                                                          {2, 2});
}

TEST_CASE(
    "distributed_dem: a drifting 2D crystal slab (six contacts a sphere) equals the serial DEM bit for bit") {
  const double R = 1e-4;
  mrfluid::periodic_box<2> box({0, 0}, {1, 1}, {true, true});
  const auto start = crystal_slab(24, 12, R, {0.3, 0.05}, box);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.05});
  compare_with_serial<2, mrfluid::hertz<>, mrfluid::central_difference>(box, start, law, {}, 600);
  if (world_size() == 4)
    compare_with_serial<2, mrfluid::hertz<>, mrfluid::central_difference>(box, start, law, {}, 600, {2, 2});
}

TEST_CASE("distributed_dem: a slab large enough for the threads' chunks equals the serial DEM bit for bit") {
  // 8000 spheres: every rank of two holds over 4096 particles and pairs, so with OMP_NUM_THREADS=2
  // (unit_mpi_2t: 2 ranks x 2 threads) the integrator, the search and the pair forces run on both
  // threads of each rank (core/parallel.hpp: chunks of at least 2048)
  const double R = 1e-4;
  mrfluid::periodic_box<2> box({0, 0}, {1, 1}, {true, true});
  const auto start = crystal_slab(100, 80, R, {0.3, 0.05}, box);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.05});
  // cut across x, the slab's long side: every rank holds a part of it (the smallest faces would cut
  // across y, leaving the slab on one rank)
  compare_with_serial<2, mrfluid::hertz<>, mrfluid::central_difference>(box, start, law, {}, 200,
                                                                        {std::size_t(world_size()), 1});
}

TEST_CASE(
    "distributed_dem: a periodic 3D linear-spring gas with velocity Verlet equals the serial DEM bit for "
    "bit") {
  const double R = 1e-4;
  const mrfluid::periodic_box<3> box({0, 0, 0}, {16 * R, 14 * R, 12 * R}, {true, true, true});
  const auto start = gas<3>(box, 300, R, 0.05, 11);
  const mrfluid::linear_spring_dashpot<> law({.stiffness = 50.0, .restitution = 0.8});
  compare_with_serial<3, mrfluid::linear_spring_dashpot<>, mrfluid::velocity_verlet>(box, start, law, {},
                                                                                     800);
  if (world_size() == 4)
    compare_with_serial<3, mrfluid::linear_spring_dashpot<>, mrfluid::velocity_verlet>(box, start, law, {},
                                                                                       800, {1, 2, 2});
}

TEST_CASE(
    "distributed_dem: fixed dipoles chaining in a 2D gas equal the serial coupled stepper bit for bit") {
  compare_chaining_with_serial(mrfluid::fixed_dipole<2>({chaining_field(4e4), 4.0, 0.0}));
}

TEST_CASE(
    "distributed_dem: the cutoff-tabulated model (fixed moments) equals the serial coupled stepper bit for "
    "bit") {
  // identical spheres (the table is for a pair of equal spheres); mu_r = 5 and a coarse table keep
  // the build cheap: the check is the plumbing across ranks, bit for bit
  mrfluid::cutoff_tabulated<2>::params prm;
  prm.magnetic = chaining_field(4e4);
  prm.magnetic.mu_p = 5 * prm.magnetic.mu_f;
  prm.table.gap_offset = 1e-2;
  prm.table.nodes = 16;
  compare_chaining_with_serial(mrfluid::cutoff_tabulated<2>(prm), 1.0);
}

TEST_CASE(
    "distributed_dem: mutual dipoles by CG across ranks follow the serial coupled stepper to round-off") {
  using magnet_t = mrfluid::mutual_dipole<2, double, mrfluid::conjugate_gradient>;
  using stepper_t =
      mrfluid::coupled_stepper<mrfluid::no_lattice<2>, mrfluid::no_collision, mrfluid::hertz<>, magnet_t,
                               mrfluid::central_difference, mrfluid::no_hydrodynamics>;
  magnet_t::params prm;
  prm.magnetic = chaining_field(1.5e4);
  const magnet_t magnet(prm);
  const double R = 1e-4;
  const mrfluid::periodic_box<2> box({0, 0}, {60 * R, 40 * R}, {true, true});
  const auto start = gas<2>(box, 300, R, 0.02, 13);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.2});
  const double dt = mrfluid::dem_system<2, mrfluid::hertz<>>(start, box, law).recommended_time_step();
  mrfluid::distributed_dem<2, mrfluid::hertz<>, mrfluid::central_difference, magnet_t> dist(
      MPI_COMM_WORLD, start, box, law, law, {}, magnet);
  stepper_t reference(mrfluid::dem_system<2, mrfluid::hertz<>>(start, box, law), magnet, {}, dt);
  // the moments differ at round-off from the first solve on (the dot products are summed in
  // another order; on one rank, and below 512 particles, in the same), and the contacts amplify it:
  // measured on 2-4 ranks, moments 2e-16 .. 4e-16 after 10 steps; positions 4e-14 .. 6e-14 R and
  // moments 1e-14 after 300; positions 1e-11 .. 1e-10 R after 1000. The bounds leave 100-1000x;
  // a wrong exchange errs by O(1).
  struct bound {
    std::size_t steps;
    double position, moment;
  };
  for (const bound b : {bound{10, 1e-14, 1e-13}, bound{300, 1e-11, 1e-12}, bound{1000, 1e-7, 1e-8}}) {
    while (dist.steps() < b.steps) reference.step(), dist.step(dt);
    const auto all = dist.gather_particles();
    if (world_rank() == 0) {
      const auto [dx, dm] = largest_differences(all, reference.particles());
      MESSAGE("CG across ranks after " << b.steps << " steps: positions within " << dx
                                       << " R, moments within " << dm);
      CHECK(dx <= b.position);
      CHECK(dm <= b.moment);
    }
  }
}

TEST_CASE(
    "distributed_dem: mutual dipoles by Jacobi across ranks equal the serial coupled stepper bit for bit") {
  // every sweep's moments are the serial ones; only the stopping rule's sums are reduced in another
  // order, which could move the last sweep only at a tolerance crossed within round-off
  mrfluid::mutual_dipole<2, double, mrfluid::jacobi>::params prm;
  prm.magnetic = chaining_field(1.5e4);  // the mutual moments near contact are ~3x the fixed ones
  compare_chaining_with_serial(mrfluid::mutual_dipole<2, double, mrfluid::jacobi>(prm));
}

TEST_CASE(
    "distributed_dem: checkpoints, written in parallel or in one file, restart on any rank count and pass "
    "between the serial and the distributed DEM") {
  const double R = 1e-4;
  const mrfluid::periodic_box<2> box({0, 0}, {48 * R, 30 * R}, {true, false});
  const auto start = gas<2>(box, 180, R, 0.05, 3);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.1});
  const std::vector<mrfluid::flat_wall<2>> walls{
      mrfluid::flat_wall<2>::make({0, 0}, {0, 1}),
      mrfluid::flat_wall<2>::make({0, 30 * R}, {0, -1}, {0.02, 0})};
  using serial_system = mrfluid::dem_system<2, mrfluid::hertz<>, mrfluid::velocity_verlet>;
  using dist_system = mrfluid::distributed_dem<2, mrfluid::hertz<>, mrfluid::velocity_verlet>;
  serial_system whole(start, box, law, law, walls);
  const double dt = whole.recommended_time_step();
  const std::size_t half = 500;
  for (std::size_t s = 0; s < 2 * half; ++s) whole.step(dt);

  // a directory every rank sees (the test runs on one machine)
  const auto dir = std::filesystem::temp_directory_path() / "mrfluid_test_distributed_dem";
  if (world_rank() == 0) std::filesystem::create_directories(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto from_dist = dir / "distributed.ckpt", from_serial = dir / "serial.ckpt";
  const auto in_parts = dir / "parts.ckpt", late = dir / "late.ckpt";

  // distributed for half the run, saved in parallel (each rank its part) and in one file; a serial
  // system loads the one file and finishes
  {
    dist_system first(MPI_COMM_WORLD, start, box, law, law, walls);
    for (std::size_t s = 0; s < half; ++s) first.step(dt);
    first.save_serial(from_dist);
    first.save(in_parts);
    first.step(dt);
    first.save(late);  // a step later: its parts do not belong to in_parts' index
  }
  // the parts, loaded on this rank count and on rank 0 alone, finish on the serial run's bits
  {
    dist_system again(MPI_COMM_WORLD, start, box, law, law, walls);
    again.load(in_parts);
    for (std::size_t s = 0; s < half; ++s) again.step(dt);
    const auto all = again.gather_particles();
    if (world_rank() == 0) CHECK(differing(all, whole.particles()) == 0);
    MPI_Comm alone = MPI_COMM_NULL;
    MPI_Comm_split(MPI_COMM_WORLD, world_rank() == 0 ? 0 : MPI_UNDEFINED, 0, &alone);
    if (alone != MPI_COMM_NULL) {
      dist_system single(alone, start, box, law, law, walls);
      single.load(in_parts);
      for (std::size_t s = 0; s < half; ++s) single.step(dt);
      CHECK(differing(single.gather_particles(), whole.particles()) == 0);
      MPI_Comm_free(&alone);
    }
    // a part of another save (an interrupted save) is refused on every rank, naming the part
    MPI_Barrier(MPI_COMM_WORLD);
    if (world_rank() == 0)
      std::filesystem::copy_file(late.string() + ".part0", in_parts.string() + ".part0",
                                 std::filesystem::copy_options::overwrite_existing);
    MPI_Barrier(MPI_COMM_WORLD);
    dist_system mixed(MPI_COMM_WORLD, start, box, law, law, walls);
    CHECK_THROWS_WITH_AS(mixed.load(in_parts), doctest::Contains("checkpoint part 0 steps"),
                         mrfluid::invalid_parameter);
    CHECK(mixed.steps() == 0);
  }
  if (world_rank() == 0) {
    serial_system rest(start, box, law, law, walls);
    rest.load(mrfluid::checkpoint_reader(from_dist), "");
    for (std::size_t s = 0; s < half; ++s) rest.step(dt);
    CHECK(differing(rest.particles(), whole.particles()) == 0);
    CHECK(rest.neighbours().rebuilds() == whole.neighbours().rebuilds());
    // and the serial half, saved, for the next part
    serial_system begin(start, box, law, law, walls);
    for (std::size_t s = 0; s < half; ++s) begin.step(dt);
    mrfluid::checkpoint_writer w;
    begin.save(w, "");
    w.write(from_serial);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  // serial for half the run, saved; a distributed system on this rank count loads it and finishes
  dist_system second(MPI_COMM_WORLD, start, box, law, law, walls);
  second.load(from_serial);
  CHECK(second.steps() == half);
  for (std::size_t s = 0; s < half; ++s) second.step(dt);
  const auto all = second.gather_particles();
  const auto second_walls = second.gather_wall_forces();
  if (world_rank() == 0) {
    CHECK(differing(all, whole.particles()) == 0);
    for (std::size_t w = 0; w < walls.size(); ++w) CHECK(second_walls[w].force == whole.walls()[w].force);
  }
  // a checkpoint of another set-up is refused on every rank, naming the section, and changes nothing
  const auto other = gas<2>(box, 170, R, 0.05, 5);
  dist_system wrong(MPI_COMM_WORLD, other, box, law, law, walls);
  CHECK_THROWS_WITH_AS(wrong.load(from_serial), doctest::Contains("particles (count)"),
                       mrfluid::invalid_parameter);
  CHECK(wrong.steps() == 0);
  MPI_Barrier(MPI_COMM_WORLD);
  if (world_rank() == 0) std::filesystem::remove_all(dir);
}

TEST_CASE("distributed_dem: a rank grid that does not hold the ranks is refused on every rank") {
  int size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const double R = 1e-4;
  const mrfluid::periodic_box<2> box({0, 0}, {40 * R, 40 * R}, {true, true});
  const auto start = gas<2>(box, 50, R, 0.0, 1);
  const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3});
  using dist_system = mrfluid::distributed_dem<2, mrfluid::hertz<>>;
  CHECK_THROWS_WITH_AS(dist_system(MPI_COMM_WORLD, start, box, law, law, {}, mrfluid::central_difference{},
                                   dist_system::params{}, dist_system::coordinates{std::size_t(size) + 1, 1}),
                       doctest::Contains("ranks"), mrfluid::invalid_parameter);
}
