// The memory-bandwidth rooflines used by mrfluid's benchmarks (docs/performance.md).
//
// Bytes counted are bytes read plus bytes written, timed in thread CPU time like Google
// Benchmark's rate counters, best of several passes, measured in the same process as the kernels.
//
// The lattice roofline (measure_lattice_stream, the one lattice kernels' roofline_pct uses): exactly
// a kernel's population traffic without its arithmetic. Q arrays, the kernel's own footprint, every
// node's Q populations read and written in one loop (Q read and Q write streams at once), in place
// for the AA pattern or into a second lattice for two-lattice streaming. A single-array STREAM
// understates what the memory system gives Q concurrent streams (on the development machine ~21
// against ~28 GB/s), so a kernel measured against it could read "above 100 %" out of cache.
//
// The single-array roofline (measure_bandwidth, kept as a second counter and for the non-lattice
// benchmarks): the best of
//   - a STREAM copy,          b[i] = a[i]       (counts 8 bytes read + 8 bytes written per double)
//   - an in-place update,     a[i] = s * a[i]   (counts 8 bytes read + 8 bytes written per double)
// on arrays far larger than the last-level cache. The write-allocate read a copy pays for its
// destination is NOT counted, which is why the in-place update (which has none) usually gives the
// higher figure; the two-lattice Q-stream does not count it either, like the kernel's
// 2 Q sizeof(Real) bytes per node. A kernel that moves `bytes_per_item` per item then has the
// limit B / bytes_per_item items per second.
//
// The copy loop is kept a plain loop (not turned into memcpy, whose non-temporal stores are a
// different and, on some processors, slower kind of kernel). Array size: MRFLUID_BENCH_STREAM_MIB
// (MiB per array) if set, else max(256 MiB, 4 x the last-level cache), at most 1 GiB.
#pragma once

#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <mrfluid/lbm/populations.hpp>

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

/// How a lattice kernel moves its populations: every population of a node read once and written
/// once, either back into the same array (the AA pattern) or into a second lattice (two-lattice).
enum class lattice_traffic { in_place, two_lattice };

namespace detail {

/// One pass of the Q-array stream: for each node i, all Q arrays at i read and written (scaled by
/// s), the arrays traversed together as a lattice kernel does, so the hardware sees Q read and Q
/// write streams at once (a single-array STREAM sees one). src == dst is the in-place pattern.
template <int Q, class Real>
__attribute__((noinline)) void q_stream_pass(Real* const* src, Real* const* dst, Real s, std::size_t n) {
  [&]<std::size_t... K>(std::index_sequence<K...>) {
    const std::array<const Real*, Q> a{src[K]...};
    const std::array<Real*, Q> b{dst[K]...};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
    for (std::size_t i = 0; i < n; ++i) ((b[K][i] = s * a[K][i]), ...);
  }
  (std::make_index_sequence<std::size_t(Q)>{});
}

}  // namespace detail

/// The bandwidth (bytes read + written per second) of exactly a lattice kernel's population
/// traffic without its arithmetic: Q arrays of `nodes` Real each in mrfluid::population_storage (one
/// lattice, or two for two_lattice, swapped after each pass as the kernel swaps them), best of
/// `passes` in thread CPU time. The limit of a Q-population
/// kernel on that footprint is this / (2 Q sizeof(Real)) node updates per second.
template <int Q, class Real>
double measure_lattice_stream(lattice_traffic traffic, std::size_t nodes, int passes) {
  // mrfluid's own population storage (fills with zeros; its padding keeps the Q streams off the
  // same cache sets): the kernel's layout, byte for byte
  std::vector<population_storage<Real>> lattices;
  lattices.emplace_back(std::size_t(Q), nodes);
  if (traffic == lattice_traffic::two_lattice) lattices.emplace_back(std::size_t(Q), nodes);
  std::array<Real*, Q> a, b;
  for (std::size_t k = 0; k < std::size_t(Q); ++k) {
    a[k] = lattices.front()[k];
    b[k] = lattices.back()[k];
    std::fill(a[k], a[k] + nodes, Real(1));
  }
  int pass = 0;
  const double seconds = detail::best_seconds(passes, [&] {
    // s alternates 2 and 1/2 so the values stay bounded (exact powers of two)
    detail::q_stream_pass<Q, Real>(a.data(), b.data(), (pass++ & 1) ? Real(0.5) : Real(2), nodes);
    std::swap(a, b);
  });
  const double bytes = 2.0 * double(Q) * double(nodes) * double(sizeof(Real));
  return a[0][nodes / 2] > Real(0) ? bytes / seconds : 0.0;
}

/// The Q-stream bandwidth for one footprint, measured once per process per (Q, Real, traffic,
/// nodes) and then reused (a benchmark calls it before allocating its own lattice, so the probe's
/// memory is freed before the kernel's is taken).
template <int Q, class Real>
double lattice_stream_bandwidth(lattice_traffic traffic, std::size_t nodes) {
  static std::map<std::pair<int, std::size_t>, double> measured;
  const auto key = std::pair{int(traffic), nodes};
  if (const auto it = measured.find(key); it != measured.end()) return it->second;
  // fewer passes on the largest footprints (a pass over 4 GiB takes ~0.3 s); the best of several
  const double bytes = 2.0 * double(Q) * double(nodes) * double(sizeof(Real));
  const int passes = bytes > 2e9 ? 4 : 8;
  return measured[key] = measure_lattice_stream<Q, Real>(traffic, nodes, passes);
}

/// A kernel's items per second as a percentage of its bandwidth limit.
inline double roofline_percent(double items_per_second, double bytes_per_item, const bandwidth& b) {
  return 100.0 * items_per_second / b.limit(bytes_per_item);
}

}  // namespace mrfluid::bench
