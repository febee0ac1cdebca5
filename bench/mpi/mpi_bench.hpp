// What the MPI benchmarks share: Google Benchmark on every rank with fixed iteration counts (every
// rank must make the same collective steps); rank 0 reports, its wall time includes waiting for the
// slowest rank.
#pragma once

#include <benchmark/benchmark.h>
#include <mpi.h>

#include <mrfluid/mpi/collective.hpp>
#include <vector>

namespace mrfluid::bench {

inline int world_size() { return size_of(MPI_COMM_WORLD); }

/// Reports nothing (the ranks other than 0).
struct silent_reporter : benchmark::BenchmarkReporter {
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>&) override {}
};

/// The whole main(): MPI, the cases `register_cases` registers, rank 0's report.
template <class Register>
int run_on_every_rank(int argc, char** argv, Register&& register_cases) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  benchmark::Initialize(&argc, argv);
  register_cases();
  if (rank_in(MPI_COMM_WORLD) == 0) {
    benchmark::RunSpecifiedBenchmarks();
  } else {
    silent_reporter quiet;
    benchmark::RunSpecifiedBenchmarks(&quiet);
  }
  benchmark::Shutdown();
  MPI_Finalize();
  return 0;
}

}  // namespace mrfluid::bench
