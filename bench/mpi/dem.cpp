// distributed_dem (mpi/distributed_dem.hpp) throughput on 1, 2, ... ranks: run it under mpiexec and
// compare the rank counts (strong scaling, docs/parallel.md). With one rank the serial dem_system
// runs beside it, so the cost of the ghosts, the exchanges and the collective checks is the ratio
// of the two.
//
// Counters: Mpps    million particle updates per second (particles x steps / wall time)
//           ranks   the communicator's size
// Cases: 2D Hertz packings of 10^4 and 10^5 spheres (a jittered square lattice at 40 % area
// fraction with random velocities: collisions, rebuilds and migrations), periodic.
//
//   cmake --build build --target mrfluid_bench_mpi_dem
//   mpiexec -n 1 build/bench/mrfluid_bench_mpi_dem
//   mpiexec -n 2 build/bench/mrfluid_bench_mpi_dem    # (as root: OMPI_ALLOW_RUN_AS_ROOT=1
//   OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
#include <benchmark/benchmark.h>
#include <mpi.h>

#include "mpi_bench.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/mpi/distributed_dem.hpp>
#include <numbers>
#include <random>
#include <string>

namespace {

using mrfluid::bench::world_size;
constexpr double radius = 1e-4;

struct packing {
  mrfluid::periodic_box<2> box;
  mrfluid::particle_set<2> particles;
};

/// n = side^2 spheres on a square lattice at 40 % area fraction, each moved by up to 10 % of the
/// gap and given a random velocity (up to 0.05 m/s along each axis).
packing jittered_lattice(std::size_t side) {
  const double spacing = radius * std::sqrt(std::numbers::pi / 0.4);
  const double length = double(side) * spacing;
  packing p{mrfluid::periodic_box<2>({0, 0}, {length, length}, {true, true}), {}};
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double jitter = 0.1 * (spacing - 2 * radius);
  for (std::size_t j = 0; j < side; ++j)
    for (std::size_t i = 0; i < side; ++i) {
      const std::size_t k = p.particles.add(
          {(double(i) + 0.5) * spacing + jitter * u(rng), (double(j) + 0.5) * spacing + jitter * u(rng)},
          radius, 7000.0);
      p.particles.velocity[k] = {0.05 * u(rng), 0.05 * u(rng)};
    }
  return p;
}

const mrfluid::hertz<> law({.youngs_modulus = 1e6, .poisson_ratio = 0.3, .damping_ratio = 0.1});

void BM_distributed(benchmark::State& state, std::size_t side) {
  const packing p = jittered_lattice(side);
  mrfluid::distributed_dem<2, mrfluid::hertz<>> dem(MPI_COMM_WORLD, p.particles, p.box, law, law, {});
  const double dt = dem.recommended_time_step();
  MPI_Barrier(MPI_COMM_WORLD);
  for (auto _ : state) dem.step(dt);
  MPI_Barrier(MPI_COMM_WORLD);
  state.counters["Mpps"] = benchmark::Counter(double(state.iterations()) * double(p.particles.size()) * 1e-6,
                                              benchmark::Counter::kIsRate);
  state.counters["ranks"] = world_size();
}

void BM_serial(benchmark::State& state, std::size_t side) {
  const packing p = jittered_lattice(side);
  mrfluid::dem_system<2, mrfluid::hertz<>> dem(p.particles, p.box, law);
  const double dt = dem.recommended_time_step();
  for (auto _ : state) dem.step(dt);
  state.counters["Mpps"] = benchmark::Counter(double(state.iterations()) * double(p.particles.size()) * 1e-6,
                                              benchmark::Counter::kIsRate);
}

void register_cases() {
  for (const std::size_t side : {std::size_t{100}, std::size_t{316}}) {
    const std::string name = "2D_hertz_" + std::to_string(side * side);
    const std::int64_t steps = side == 100 ? 2000 : 300;
    benchmark::RegisterBenchmark(("distributed/" + name).c_str(), BM_distributed, side)
        ->Iterations(steps)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
    if (world_size() == 1)
      benchmark::RegisterBenchmark(("serial/" + name).c_str(), BM_serial, side)
          ->Iterations(steps)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace

int main(int argc, char** argv) { return mrfluid::bench::run_on_every_rank(argc, argv, register_cases); }
