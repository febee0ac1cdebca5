// Thread counts in the benchmarks: the threaded cases take the count as their last argument
// (`threads`), run under mrfluid::thread_count_scope and are timed in wall-clock time (CPU time
// would count the calling thread only).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdint>
#include <mrfluid/core/parallel.hpp>
#include <vector>

namespace mrfluid::bench {

/// The thread counts every threaded case runs with: 1 and 2 (this machine's cores); 1 only
/// without OpenMP.
inline std::vector<std::int64_t> thread_counts() {
  return threads_enabled ? std::vector<std::int64_t>{1, 2} : std::vector<std::int64_t>{1};
}

/// Registers the case once per thread count, `args` followed by the count.
inline void per_thread_count(benchmark::internal::Benchmark* b, std::vector<std::int64_t> args = {}) {
  args.push_back(0);
  for (const std::int64_t t : thread_counts()) {
    args.back() = t;
    b->Args(args);
  }
  b->UseRealTime();
}

/// The thread count of a case registered with per_thread_count (its last argument).
inline thread_count_scope threads_of(const benchmark::State& state, int arg) {
  return thread_count_scope(static_cast<int>(state.range(arg)));
}

}  // namespace mrfluid::bench
