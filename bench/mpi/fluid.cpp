// distributed_fluid (mpi/distributed_fluid.hpp) throughput on 1, 2, ... ranks: run it under mpiexec
// and compare the rank counts (strong scaling, docs/parallel.md). Google Benchmark on every rank with
// a fixed iteration count (every rank must make the same collective steps); rank 0 reports, its
// wall time includes waiting for the slowest rank.
//
// Counters: MLUPS        million lattice-node updates per second of the whole lattice
//           ranks        the communicator's size
// Cases: D2Q9 BGK 2048 x 2048 periodic (out of cache), the seed's 475 x 201 shear cell (walls on
// y, the top one moving; in cache), D3Q19 BGK 128^3 periodic. With one rank the serial lattice_fluid
// (two-lattice and AA streaming) runs beside it, so the cost of the blocks' ghost layers and
// exchange is the ratio of the two.
//
//   cmake --build build --target mrfluid_bench_mpi_fluid
//   mpiexec -n 1 build/bench/mrfluid_bench_mpi_fluid
//   mpiexec -n 2 build/bench/mrfluid_bench_mpi_fluid    # (as root: OMPI_ALLOW_RUN_AS_ROOT=1
//   OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
#include <benchmark/benchmark.h>
#include <mpi.h>

#include "mpi_bench.hpp"

#include <cstddef>
#include <cstdint>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/mpi/distributed_fluid.hpp>
#include <vector>

namespace {

using mrfluid::bench::world_size;

template <class L>
typename mrfluid::lattice_fluid<L>::params params_of(const std::vector<std::int64_t>& extent, bool walls) {
  typename mrfluid::lattice_fluid<L>::params p;
  for (std::size_t a = 0; a < extent.size(); ++a) p.extent[a] = static_cast<std::size_t>(extent[a]);
  p.tau = 0.75;
  p.check_interval = 0;  // the kernel and its exchange alone (see bench/lbm.cpp)
  if (walls) {
    p.boundary[1].walls = true;
    p.boundary[1].upper_velocity[0] = 0.01;
  }
  return p;
}

std::size_t nodes_of(const typename mrfluid::lattice_fluid<mrfluid::D2Q9>::params& p) {
  return p.extent[0] * p.extent[1];
}
std::size_t nodes_of(const typename mrfluid::lattice_fluid<mrfluid::D3Q19>::params& p) {
  return p.extent[0] * p.extent[1] * p.extent[2];
}

template <class L>
void BM_distributed(benchmark::State& state, std::vector<std::int64_t> extent, bool walls) {
  const auto p = params_of<L>(extent, walls);
  mrfluid::distributed_fluid<L> fluid(MPI_COMM_WORLD, p);
  MPI_Barrier(MPI_COMM_WORLD);
  for (auto _ : state) fluid.step();
  MPI_Barrier(MPI_COMM_WORLD);
  state.counters["MLUPS"] = benchmark::Counter(double(state.iterations()) * double(nodes_of(p)) * 1e-6,
                                               benchmark::Counter::kIsRate);
  state.counters["ranks"] = world_size();
}

template <class L, class Streaming>
void BM_serial(benchmark::State& state, std::vector<std::int64_t> extent, bool walls) {
  const auto p = params_of<L>(extent, walls);
  mrfluid::lattice_fluid<L, mrfluid::bgk, double, Streaming> fluid(p);
  for (auto _ : state) {
    fluid.step();
    benchmark::ClobberMemory();
  }
  state.counters["MLUPS"] = benchmark::Counter(double(state.iterations()) * double(nodes_of(p)) * 1e-6,
                                               benchmark::Counter::kIsRate);
}

void register_cases() {
  struct scene {
    const char* name;
    std::vector<std::int64_t> extent;
    bool walls;
    std::int64_t iterations;
  };
  const bool alone = world_size() == 1;
  for (const scene& s : {scene{"D2Q9_2048x2048", {2048, 2048}, false, 20},
                         scene{"D2Q9_seed_cell_475x201", {475, 201}, true, 600}}) {
    benchmark::RegisterBenchmark((std::string("distributed/") + s.name).c_str(),
                                 BM_distributed<mrfluid::D2Q9>, s.extent, s.walls)
        ->Iterations(s.iterations)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    if (alone) {
      benchmark::RegisterBenchmark((std::string("serial_two_lattice/") + s.name).c_str(),
                                   BM_serial<mrfluid::D2Q9, mrfluid::two_lattice>, s.extent, s.walls)
          ->Iterations(s.iterations)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark((std::string("serial_aa/") + s.name).c_str(),
                                   BM_serial<mrfluid::D2Q9, mrfluid::aa_pattern>, s.extent, s.walls)
          ->Iterations(s.iterations)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  const std::vector<std::int64_t> cube{128, 128, 128};
  benchmark::RegisterBenchmark("distributed/D3Q19_128^3", BM_distributed<mrfluid::D3Q19>, cube, false)
      ->Iterations(15)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  if (alone) {
    benchmark::RegisterBenchmark("serial_two_lattice/D3Q19_128^3",
                                 BM_serial<mrfluid::D3Q19, mrfluid::two_lattice>, cube, false)
        ->Iterations(15)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("serial_aa/D3Q19_128^3", BM_serial<mrfluid::D3Q19, mrfluid::aa_pattern>,
                                 cube, false)
        ->Iterations(15)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace

int main(int argc, char** argv) { return mrfluid::bench::run_on_every_rank(argc, argv, register_cases); }
