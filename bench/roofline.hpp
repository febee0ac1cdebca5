// The memory-bandwidth roofline used by mrfluid's benchmarks.
//
// Definition (docs/performance.md): the sustainable bandwidth B of one core is the best of
//   - a STREAM copy,          b[i] = a[i]       (counts 8 bytes read + 8 bytes written per double)
//   - an in-place update,     a[i] = s * a[i]   (counts 8 bytes read + 8 bytes written per double)
// measured in the same process as the kernels, on arrays far larger than the last-level cache,
// best (shortest) of several passes, timed in thread CPU time like Google Benchmark's counters. Bytes counted
// are bytes read plus bytes written: the write-allocate read a copy pays for its destination is NOT counted,
// which is why the in-place update (which has none) usually gives the higher figure. A kernel that moves
// `bytes_per_item` per item then has the limit B / bytes_per_item items per second; for a lattice Boltzmann
// node update, bytes_per_item = 2 Q sizeof(Real) (each population read once and written once).
//
// The copy loop is kept a plain loop (not turned into memcpy, whose non-temporal stores are a
// different and, on some processors, slower kind of kernel). Array size: MRFLUID_BENCH_STREAM_MIB
// (MiB per array) if set, else max(256 MiB, 4 x the last-level cache), at most 1 GiB.
#pragma once

#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>

namespace mrfluid::bench {

/// Bandwidths in bytes per second (read + written), and the array size used.
struct bandwidth {
  double copy = 0.0;    ///< b[i] = a[i]
  double update = 0.0;  ///< a[i] = s * a[i]
  std::size_t array_bytes = 0;
  [[nodiscard]] double best() const noexcept { return std::max(copy, update); }
  /// The roofline for a kernel moving bytes_per_item per item: items per second.
  [[nodiscard]] double limit(double bytes_per_item) const noexcept { return best() / bytes_per_item; }
};

/// Bytes one lattice Boltzmann node update moves: each of the Q populations read once, written once.
template <class Real>
constexpr double lbm_bytes_per_node(int q) noexcept {
  return 2.0 * static_cast<double>(q) * static_cast<double>(sizeof(Real));
}

namespace detail {

inline std::size_t last_level_cache_bytes() {
  long llc = -1;
#ifdef _SC_LEVEL3_CACHE_SIZE
  llc = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
#ifdef _SC_LEVEL2_CACHE_SIZE
  if (llc <= 0) llc = sysconf(_SC_LEVEL2_CACHE_SIZE);
#endif
  return llc > 0 ? static_cast<std::size_t>(llc) : std::size_t(64) << 20;
}

inline std::size_t stream_array_bytes() {
  if (const char* env = std::getenv("MRFLUID_BENCH_STREAM_MIB")) {
    const long mib = std::strtol(env, nullptr, 10);
    if (mib > 0) return static_cast<std::size_t>(mib) << 20;
  }
  const std::size_t want = std::max(std::size_t(256) << 20, 4 * last_level_cache_bytes());
  return std::min(want, std::size_t(1) << 30);
}

struct aligned_free {
  void operator()(double* p) const noexcept { ::operator delete[](p, std::align_val_t(64)); }
};
using buffer = std::unique_ptr<double[], aligned_free>;
inline buffer allocate(std::size_t n) {
  return buffer(static_cast<double*>(::operator new[](n * sizeof(double), std::align_val_t(64))));
}

inline void clobber() noexcept { asm volatile("" : : : "memory"); }

#if defined(__GNUC__) && !defined(__clang__)
#define MRFLUID_BENCH_NO_MEMCPY __attribute__((noinline, optimize("no-tree-loop-distribute-patterns")))
#else
#define MRFLUID_BENCH_NO_MEMCPY __attribute__((noinline))
#endif

MRFLUID_BENCH_NO_MEMCPY inline void stream_copy(const double* __restrict__ a, double* __restrict__ b,
                                                std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) b[i] = a[i];
}

__attribute__((noinline)) inline void stream_update(double* __restrict__ a, double s, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) a[i] = s * a[i];
}

#undef MRFLUID_BENCH_NO_MEMCPY

/// CPU time of the calling thread [s]: the clock Google Benchmark divides its rate counters by,
/// so bandwidth and kernel throughput are measured alike (on a quiet machine it equals wall time).
inline double thread_seconds() noexcept {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <class F>
double best_seconds(int passes, F&& f) {
  double best = 1e300;
  for (int p = 0; p < passes; ++p) {
    const double t0 = thread_seconds();
    f();
    clobber();
    best = std::min(best, thread_seconds() - t0);
  }
  return best;
}

}  // namespace detail

/// The STREAM copy bandwidth b[i] = a[i] (bytes read + written per second), best of `passes`.
inline double measure_copy(int passes, std::size_t array_bytes) {
  const std::size_t n = array_bytes / sizeof(double);
  auto a = detail::allocate(n);
  auto b = detail::allocate(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = 1.0 + 1e-9 * static_cast<double>(i & 1023), b[i] = 0.0;
  const double bytes = 2.0 * static_cast<double>(n * sizeof(double));
  const double bw = bytes / detail::best_seconds(passes, [&] { detail::stream_copy(a.get(), b.get(), n); });
  return b[n / 2] == a[n / 2] ? bw : 0.0;  // keeps the copy observable
}

/// The in-place update bandwidth a[i] = s a[i] (bytes read + written per second), best of `passes`.
inline double measure_update(int passes, std::size_t array_bytes) {
  const std::size_t n = array_bytes / sizeof(double);
  auto a = detail::allocate(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = 1.0;
  const double bytes = 2.0 * static_cast<double>(n * sizeof(double));
  // s alternates 2 and 1/2 so the values stay bounded (exact powers of two).
  int pass = 0;
  const double bw = bytes / detail::best_seconds(
                                passes, [&] { detail::stream_update(a.get(), (pass++ & 1) ? 0.5 : 2.0, n); });
  return a[n / 3] > 0.0 ? bw : 0.0;
}

/// Measures the single-thread bandwidth: best of `passes` passes of each kernel; array_bytes = 0
/// takes the default size (see the top of this file).
inline bandwidth measure_bandwidth(int passes = 6, std::size_t array_bytes = 0) {
  if (array_bytes == 0) array_bytes = detail::stream_array_bytes();
  array_bytes = array_bytes / sizeof(double) * sizeof(double);
  bandwidth result;
  result.array_bytes = array_bytes;
  result.copy = measure_copy(passes, array_bytes);
  result.update = measure_update(passes, array_bytes);
  return result;
}

/// The default array size for the bandwidth measurement.
inline std::size_t default_stream_bytes() { return detail::stream_array_bytes(); }

/// The bandwidth measured once per process (first call measures), shared by all benchmarks.
inline const bandwidth& process_bandwidth() {
  static const bandwidth b = measure_bandwidth();
  return b;
}

/// A kernel's items per second as a percentage of its bandwidth limit.
inline double roofline_percent(double items_per_second, double bytes_per_item, const bandwidth& b) {
  return 100.0 * items_per_second / b.limit(bytes_per_item);
}

}  // namespace mrfluid::bench
