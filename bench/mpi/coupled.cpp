// distributed_coupled_stepper (mpi/distributed_coupled_stepper.hpp) on the seed's shear scene
// (bench/seed_shear_scene.hpp: 475 x 201 D2Q9 PSM lattice, 341 spheres, walls, fixed dipoles) on
// 1, 2, ... ranks: run it under mpiexec and compare the rank counts (strong scaling,
// docs/parallel.md). With one rank the serial coupled_stepper (two-lattice streaming, as the
// blocks stream) runs beside it: the ratio is the cost of the blocks, ghosts and exchanges.
//
// Counters: steps_per_s  fluid steps (each with its DEM sub-steps) per second of wall time
//           MLUPS        lattice node updates per second
//           ranks        the communicator's size
//
//   cmake --build build --target mrfluid_bench_mpi_coupled
//   mpiexec -n 1 build/bench/mrfluid_bench_mpi_coupled
//   mpiexec -n 2 build/bench/mrfluid_bench_mpi_coupled    # (as root: OMPI_ALLOW_RUN_AS_ROOT=1
//   OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
#include <benchmark/benchmark.h>
#include <mpi.h>

#include "../seed_shear_scene.hpp"
#include "mpi_bench.hpp"

#include <cstddef>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/psm.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/mpi/distributed_coupled_stepper.hpp>

namespace {

using namespace mrfluid;
using namespace mrfluid::bench::seed_shear;
using mrfluid::bench::world_size;
using psm_t = psm<bgk, psm_weighting::noble_torczynski, psm_solid::noble_torczynski>;
using dem_t = dem_system<2, hertz<double>, central_difference>;
using magnet_t = fixed_dipole<2>;
constexpr std::int64_t steps = 300;

void set_counters(benchmark::State& state) {
  state.counters["steps_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MLUPS"] =
      benchmark::Counter(double(state.iterations()) * double(nx * ny) * 1e-6, benchmark::Counter::kIsRate);
  state.counters["ranks"] = world_size();
}

double dem_step() {
  return dem_t(particles(), box(), pair_law(), wall_law(), walls()).recommended_time_step();
}

void BM_distributed(benchmark::State& state) {
  distributed_coupled_stepper<D2Q9, psm_t, hertz<double>, magnet_t> s(
      MPI_COMM_WORLD, fluid(), psm_t{}, units(), particles(), box(), pair_law(), wall_law(), walls(),
      magnet_t({magnetism()}), central_difference{}, dem_params<double>{}, dem_step());
  s.run(5);
  MPI_Barrier(MPI_COMM_WORLD);
  for (auto _ : state) s.step();
  MPI_Barrier(MPI_COMM_WORLD);
  set_counters(state);
  state.counters["substeps"] = s.substeps();
}

void BM_serial(benchmark::State& state) {
  coupled_stepper<D2Q9, psm_t, hertz<double>, magnet_t, central_difference, resolved_lattice> s(
      lattice_fluid<D2Q9, psm_t, double>(fluid()), units(),
      dem_t(particles(), box(), pair_law(), wall_law(), walls()), magnet_t({magnetism()}), dem_step());
  s.run(5);
  for (auto _ : state) s.step();
  set_counters(state);
  state.counters["substeps"] = s.substeps();
}

void register_cases() {
  benchmark::RegisterBenchmark("distributed/seed_shear_fixed", BM_distributed)
      ->Iterations(steps)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  if (world_size() == 1)
    benchmark::RegisterBenchmark("serial/seed_shear_fixed", BM_serial)
        ->Iterations(steps)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
}

}  // namespace

int main(int argc, char** argv) { return mrfluid::bench::run_on_every_rank(argc, argv, register_cases); }
