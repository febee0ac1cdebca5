// distributed_coupled_stepper (mpi/distributed_coupled_stepper.hpp) against the serial
// coupled_stepper, under mpiexec with 1-4 ranks: a PSM fluid with a gas of colliding spheres that
// cross the blocks and the periodic edges, and a walled cell with a moving plate and fixed dipoles.
// On one rank the run is the serial one bit for bit; on more the loads of a particle over a block
// face are summed in another order, so the state agrees to round-off, bounded below.
#include <doctest/doctest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/psm.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/mpi/distributed_coupled_stepper.hpp>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "mpi_testing.hpp"

namespace {

using mrfluid::testing::capture;
using mrfluid::testing::world_rank;
using mrfluid::testing::world_size;

using V2 = Eigen::Vector2d;
// The seed's fluid (Section 6): h = 0.5 um, tau = 0.75, nu = 1e-4 m^2/s, and spheres of R = 3 h.
constexpr double h = 0.5e-6, tau = 0.75, nu = 1e-4, rho_f = 1000.0, R = 3 * h;
using psm_t = mrfluid::psm<mrfluid::bgk, mrfluid::psm_weighting::noble_torczynski,
                           mrfluid::psm_solid::noble_torczynski>;
using law_t = mrfluid::hertz<double>;

/// A scene: the fluid, the box, walls, the spheres and the contact law; the same on every rank.
struct scene {
  mrfluid::fluid_params<2, double> fluid;
  mrfluid::periodic_box<2> box{V2(0, 0), V2(1, 1), {true, true}};
  std::vector<mrfluid::flat_wall<2>> walls;
  mrfluid::particle_set<2> particles;
  law_t law{{.youngs_modulus = 2e5, .poisson_ratio = 0.29, .damping_ratio = 0.2}};
};

/// nx x ny nodes, `n` spheres of R = 3 h (density 3 rho_f: the fluid's loads matter) at random
/// positions no two closer than 2.05 R, with random velocities of up to `speed` lattice units per
/// step; walls across y (the upper one moving along x at 0.05 lattice units) when `walls`.
scene make_scene(std::size_t nx, std::size_t ny, std::size_t n, double speed, bool walls, unsigned seed) {
  const mrfluid::unit_converter units(h, tau, nu, rho_f);
  scene s;
  s.fluid.extent = {nx, ny};
  s.fluid.tau = tau;
  s.box = mrfluid::periodic_box<2>(V2(0, 0), V2(double(nx) * h, double(ny) * h), {true, !walls});
  if (walls) {
    s.fluid.boundary[1].walls = true;
    s.fluid.boundary[1].upper_velocity = {0.05, 0.0};
    s.walls = {
        mrfluid::flat_wall<2>::make(V2(0, 0), V2(0, 1)),
        mrfluid::flat_wall<2>::make(V2(0, double(ny) * h), V2(0, -1), V2(0.05 * units.lattice_speed(), 0))};
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<V2> placed;
  while (placed.size() < n) {
    const double margin = walls ? 1.1 * R : 0.0;
    const V2 x(u(rng) * s.box.length()[0], margin + u(rng) * (s.box.length()[1] - 2 * margin));
    const bool free = std::all_of(placed.begin(), placed.end(),
                                  [&](const V2& y) { return s.box.minimum_image(x, y).norm() > 2.05 * R; });
    if (!free) continue;
    placed.push_back(x);
    const std::size_t i = s.particles.add(x, R, 3 * rho_f);
    s.particles.velocity[i] = speed * units.lattice_speed() * V2(2 * u(rng) - 1, 2 * u(rng) - 1);
  }
  return s;
}

/// The largest differences between the serial and the distributed run: positions [R], velocities
/// (relative to the largest speed), populations (absolute; they are ~1/9 .. 4/9).
struct differences {
  double position = 0, velocity = 0, populations = 0;
  std::size_t bits = 0;  ///< values that differ in any bit (particles' state and populations)
};

/// The global indices of this rank's owned particles, sorted.
template <class Dem>
std::vector<std::uint64_t> owned_ids(const Dem& dem) {
  std::vector<std::uint64_t> ids;
  for (const auto i : dem.owned()) ids.push_back(dem.global_indices()[i]);
  return ids;  // local particles are in global order
}

/// Fluid plus particle momentum in lattice units per unit depth (on every rank), with the impulse
/// still pending (the last held load, applied over the next sub-step), as the serial stepper's test
/// counts it (tests/unit/coupling/test_stepper_coupled.cpp).
template <class Stepper>
V2 total_momentum(const Stepper& s, const mrfluid::unit_converter& units) {
  const std::vector<double> f = s.fluid().gather_populations();
  const auto particles = s.dem().gather_particles();
  const double momentum_unit = rho_f * h * h * units.lattice_speed();  // per unit depth
  V2 mine = V2::Zero();
  if (world_rank() == 0) {
    const std::size_t nodes = f.size() / 9;
    for (std::size_t i = 0; i < 9; ++i) {
      double sum = 0;
      for (std::size_t n = 0; n < nodes; ++n) sum += f[i * nodes + n];
      mine += sum * V2(mrfluid::D2Q9::c[i][0], mrfluid::D2Q9::c[i][1]);
    }
    for (std::size_t k = 0; k < particles.size(); ++k)
      mine += particles.mass[k] * particles.velocity[k] / (2 * particles.radius[k]) / momentum_unit;
  }
  if (s.steps() > 0) {
    const auto& held = s.dem().held_loads();
    for (const auto i : s.dem().owned()) mine += held.force[i] / double(s.substeps());
  }
  V2 all;
  MPI_Allreduce(mine.data(), all.data(), 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return all;
}

template <class Magnet>
differences compare(const scene& sc, const Magnet& magnet, std::size_t steps,
                    std::array<std::size_t, 2> ranks = {}) {
  const mrfluid::unit_converter units(h, tau, nu, rho_f);
  using serial_t = mrfluid::coupled_stepper<mrfluid::D2Q9, psm_t, law_t, Magnet, mrfluid::central_difference,
                                            mrfluid::resolved_lattice>;
  using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, psm_t, double>;
  using dem_t = mrfluid::dem_system<2, law_t, mrfluid::central_difference>;
  using dist_t = mrfluid::distributed_coupled_stepper<mrfluid::D2Q9, psm_t, law_t, Magnet>;
  mrfluid::dem_params<double> dp;
  const double max_dem_dt = dem_t(sc.particles, sc.box, sc.law, sc.law, sc.walls).recommended_time_step();
  const auto serial_magnet = [&] {
    if constexpr (std::is_same_v<Magnet, mrfluid::no_magnetism>) {
      return typename serial_t::magnetic_type{};
    } else {
      return magnet;
    }
  }();
  serial_t serial(fluid_t(sc.fluid), units, dem_t(sc.particles, sc.box, sc.law, sc.law, sc.walls, {}, dp),
                  serial_magnet, max_dem_dt);
  dist_t dist(MPI_COMM_WORLD, sc.fluid, psm_t{}, units, sc.particles, sc.box, sc.law, sc.law, sc.walls,
              magnet, {}, dp, max_dem_dt, ranks);
  CHECK(dist.substeps() == serial.substeps());
  const V2 momentum0 = total_momentum(dist, units);
  // migrations: particles that arrive at a rank (owned after a step, not before), over all ranks
  std::vector<std::uint64_t> owned_before = owned_ids(dist.dem());
  unsigned long long arrived = 0, arrivals = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    serial.step(), dist.step();
    const std::vector<std::uint64_t> owned_now = owned_ids(dist.dem());
    for (const auto id : owned_now)
      arrived += !std::binary_search(owned_before.begin(), owned_before.end(), id);
    owned_before = owned_now;
  }
  const auto all = dist.dem().gather_particles();
  const std::vector<double> f = dist.fluid().gather_populations();
  MPI_Allreduce(&arrived, &arrivals, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  if (world_size() > 1) CHECK(arrivals > 0);
  // fluid plus particles keep their momentum (no walls, no body force): round-off over the steps
  if (sc.walls.empty()) {
    const V2 momentum1 = total_momentum(dist, units);
    // 1e-10 of the start: far above the round-off of sums over 2700 nodes and ~30 particles per
    // step (~1e-13 after hundreds of steps), far below a lost ghost load (~1e-3 of a particle's)
    CHECK((momentum1 - momentum0).norm() <= 1e-10 * momentum0.norm());
  }
  // mass: PSM and the fluid collision conserve it; summed over ranks in another order (1e-13:
  // ~500 ulp of a sum of a few thousand terms ~1)
  CHECK(dist.fluid().total_mass() == doctest::Approx(serial.fluid().total_mass()).epsilon(1e-13));
  CHECK(dist.dem().rebuilds() > 5);  // the scene moves: rebuilds, migrations
  differences d;
  if (world_rank() == 0) {
    const auto& ref = serial.particles();
    REQUIRE(all.size() == ref.size());
    double v_max = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) v_max = std::max(v_max, ref.velocity[i].norm());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      d.position = std::max(d.position, (all.position[i] - ref.position[i]).norm() / R);
      d.velocity = std::max(d.velocity, (all.velocity[i] - ref.velocity[i]).norm() / v_max);
      d.bits += all.position[i] != ref.position[i] || all.velocity[i] != ref.velocity[i] ||
                all.omega[i] != ref.omega[i] || all.force[i] != ref.force[i];
    }
    capture c;
    serial.fluid().save(c, "");
    const std::vector<double>& g = c.doubles.at("populations");
    REQUIRE(g.size() == f.size());
    for (std::size_t k = 0; k < f.size(); ++k) {
      d.populations = std::max(d.populations, std::abs(f[k] - g[k]));
      d.bits += f[k] != g[k];
    }
  }
  MPI_Bcast(&d.position, 3, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  unsigned long long bits = d.bits;
  MPI_Bcast(&bits, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  d.bits = std::size_t(bits);
  MESSAGE(world_size() << " ranks: positions " << d.position << " R, velocities " << d.velocity
                       << ", populations " << d.populations << ", differing values " << d.bits
                       << ", rebuilds " << dist.dem().rebuilds() << ", migrations " << arrivals);
  return d;
}

/// Bounds on more than one rank: the loads differ at round-off (1e-16 relative) from the first
/// fluid step on, and the collisions amplify it. Measured after 800 steps on 2-4 ranks: positions
/// 0.8e-14 .. 2.5e-14 R, velocities 0.5e-14 .. 1.7e-14 of the largest speed, populations 0.6e-15 ..
/// 1.5e-15; the bounds leave 40-70x. A load left out (the ghosts' parts not summed into their owners)
/// errs by 0.2-0.5 R and the ghosts' angular velocities not forwarded by 7e-3 R (300 steps).
void check_round_off(const differences& d, double position, double velocity, double populations) {
  if (world_size() == 1) {
    CHECK(d.bits == 0);  // one rank: the serial run bit for bit
    return;
  }
  CHECK(d.position <= position);
  CHECK(d.velocity <= velocity);
  CHECK(d.populations <= populations);
}

}  // namespace

TEST_CASE(
    "distributed_coupled_stepper: a PSM fluid with a colliding gas follows the serial coupled stepper") {
  const scene sc = make_scene(60, 45, 28, 0.05, false, 5);
  const auto d = compare(sc, mrfluid::no_magnetism{}, 800);
  check_round_off(d, 1e-12, 1e-12, 1e-13);
  if (world_size() == 4) {  // x cut too: particles seen across a cut periodic edge, corner ghosts
    const auto d2 = compare(sc, mrfluid::no_magnetism{}, 800, {2, 2});
    check_round_off(d2, 1e-12, 1e-12, 1e-13);
  }
}

TEST_CASE(
    "distributed_coupled_stepper: a walled cell with a moving plate and fixed dipoles follows the serial "
    "coupled stepper") {
  auto magnetics = mrfluid::magnetic_properties<2>::seed();
  magnetics.H0 = {0.0, 5e4};
  const mrfluid::fixed_dipole<2> magnet({magnetics, 4.0, 0.0});
  const scene sc = make_scene(48, 60, 24, 0.05, true, 9);
  // the blocks along x: the shear flow carries the particles across them
  const auto d = compare(sc, magnet, 800, {std::size_t(world_size()), 1});
  check_round_off(d, 1e-12, 1e-12, 1e-13);
}

TEST_CASE("distributed_coupled_stepper: a checkpoint restarts the run bit for bit") {
  const mrfluid::unit_converter units(h, tau, nu, rho_f);
  using dem_t = mrfluid::dem_system<2, law_t, mrfluid::central_difference>;
  using dist_t = mrfluid::distributed_coupled_stepper<mrfluid::D2Q9, psm_t, law_t>;
  const scene sc = make_scene(60, 45, 28, 0.05, false, 5);
  const mrfluid::dem_params<double> dp;
  const double max_dem_dt = dem_t(sc.particles, sc.box, sc.law).recommended_time_step();
  const auto make = [&] {
    return std::make_unique<dist_t>(MPI_COMM_WORLD, sc.fluid, psm_t{}, units, sc.particles, sc.box, sc.law,
                                    sc.law, sc.walls, mrfluid::no_magnetism{}, mrfluid::central_difference{},
                                    dp, max_dem_dt);
  };
  const std::size_t half = 200;
  const auto whole = make();
  whole->run(2 * half);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mrfluid_test_distributed_coupled_" + std::to_string(world_size()));
  if (world_rank() == 0) std::filesystem::create_directories(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto path = dir / "coupled.ckpt";
  {
    const auto first = make();
    first->run(half);
    first->save(path);
  }
  const auto second = make();
  second->load(path);
  CHECK(second->steps() == half);
  second->run(half);
  const auto a = whole->dem().gather_particles(), b = second->dem().gather_particles();
  const auto fa = whole->fluid().gather_populations(), fb = second->fluid().gather_populations();
  if (world_rank() == 0) {
    REQUIRE(a.size() == b.size());
    std::size_t bad = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      bad += a.position[i] != b.position[i] || a.velocity[i] != b.velocity[i] || a.omega[i] != b.omega[i] ||
             a.force[i] != b.force[i];
    CHECK(bad == 0);
    CHECK(fa == fb);
  }
  // parts of two saves are refused on every rank, and the stepper keeps its state
  MPI_Barrier(MPI_COMM_WORLD);
  {
    const auto other = make();
    other->run(1);
    other->save(dir / "mixed.ckpt");
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (world_rank() == 0)
    std::filesystem::copy_file(dir / "coupled.ckpt.dem", dir / "mixed.ckpt.dem",
                               std::filesystem::copy_options::overwrite_existing);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto third = make();
  third->run(3);
  const auto before = third->fluid().gather_populations();
  CHECK_THROWS_WITH_AS(third->load(dir / "mixed.ckpt"), doctest::Contains("checkpoint dem steps"),
                       mrfluid::invalid_parameter);
  CHECK(third->steps() == 3);
  CHECK(third->fluid().steps_done() == 3);
  CHECK(third->fluid().gather_populations() == before);
  MPI_Barrier(MPI_COMM_WORLD);
  if (world_rank() == 0) std::filesystem::remove_all(dir);
}

TEST_CASE(
    "distributed_coupled_stepper: blocks too wide for a particle's image along a cut periodic axis are "
    "refused") {
  if (world_size() != 2) return;  // the case needs two ranks along x
  // 13 nodes along x over 2 ranks: 6 nodes beyond the wider block, fewer than 2 R / h + 1 = 7, so a
  // sphere could cover both ends of that block through two images. Without a skin the contact
  // search range 2 R = 6 h still fits half the box (the DEM's own check, which a skin makes the
  // stricter one).
  const mrfluid::unit_converter units(h, tau, nu, rho_f);
  mrfluid::dem_params<double> no_skin;
  no_skin.skin_fraction = 0;
  const scene sc = make_scene(13, 40, 1, 0.0, false, 1);
  using dist_t = mrfluid::distributed_coupled_stepper<mrfluid::D2Q9, psm_t, law_t>;
  CHECK_THROWS_WITH_AS(
      dist_t(MPI_COMM_WORLD, sc.fluid, psm_t{}, units, sc.particles, sc.box, sc.law, sc.law, sc.walls,
             mrfluid::no_magnetism{}, mrfluid::central_difference{}, no_skin, units.time_step(), {2, 1}),
      doctest::Contains("ranks along axis 0"), mrfluid::invalid_parameter);
}
