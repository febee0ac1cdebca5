// Threads: the one place mrfluid starts them (OpenMP, the compiler's runtime; built in when the
// build defines MRFLUID_OPENMP, which the CMake option of the same name does).
//
// Every parallel loop of the library is a parallel_for over n work items split into contiguous
// chunks, one per thread, in order: [n t / T, n (t + 1) / T) for thread t of T. A loop whose items
// write disjoint data (lattice rows, particles, pairs into their own slots) then gives the same
// bits for any T, because every item does the same arithmetic in the same order; reductions are
// made deterministic by their callers (per-item results summed in item order, never atomics). So a
// run with 1, 2 or 7 threads gives the same results bit for bit (tests/unit/core/test_threads.cpp).
//
// An exception thrown by an item stops that thread's chunk; after the loop the exception of the
// lowest chunk is rethrown, which is the one a serial loop would have thrown first (the chunks are
// in item order and each stops at its first failure).
//
// The thread count is OpenMP's (OMP_NUM_THREADS, or set_thread_count); without OpenMP it is 1 and
// parallel_for calls the body once on the whole range, the serial code exactly.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <limits>
#include <utility>
#include <vector>

#include "mrfluid/core/errors.hpp"

#if defined(MRFLUID_OPENMP)
#include <omp.h>
#endif

namespace mrfluid {

/// Whether this build runs the hot loops on threads (OpenMP).
#if defined(MRFLUID_OPENMP)
inline constexpr bool threads_enabled = true;
#else
inline constexpr bool threads_enabled = false;
#endif

/// The number of threads the library's loops use when called from this thread.
[[nodiscard]] inline int thread_count() noexcept {
#if defined(MRFLUID_OPENMP)
  return omp_in_parallel() ? 1 : omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the number of threads the library's loops use when called from this thread (OpenMP's
/// omp_set_num_threads). Without OpenMP only 1 is accepted.
inline void set_thread_count(int threads) {
  require(threads >= 1, "threads", threads, "must be at least 1");
#if defined(MRFLUID_OPENMP)
  omp_set_num_threads(threads);
#else
  require(threads == 1, "threads", threads, "this build has no threads (MRFLUID_OPENMP is off): only 1");
#endif
}

/// Sets the thread count for its lifetime and restores the previous one (tests, benchmarks).
class thread_count_scope {
 public:
  explicit thread_count_scope(int threads) : previous_(thread_count()) { set_thread_count(threads); }
  ~thread_count_scope() {
#if defined(MRFLUID_OPENMP)
    omp_set_num_threads(previous_);
#endif
  }
  thread_count_scope(const thread_count_scope&) = delete;
  thread_count_scope& operator=(const thread_count_scope&) = delete;

 private:
  int previous_;
};

/// The first item of chunk t of n items split into `chunks` contiguous chunks.
[[nodiscard]] constexpr std::size_t chunk_begin(std::size_t n, std::size_t t, std::size_t chunks) noexcept {
  // n t / chunks without overflow for any n below 2^64 / chunks
  return n / chunks * t + n % chunks * t / chunks;
}

/// The number of chunks parallel_for splits n items into: one per thread, but none below
/// min_chunk items (so 1 with one thread or fewer than 2 min_chunk items).
[[nodiscard]] inline std::size_t chunk_count(std::size_t n, std::size_t min_chunk = 1) noexcept {
  const auto threads = static_cast<std::size_t>(thread_count());
  const std::size_t most = min_chunk == 0 ? n : n / min_chunk;
  const std::size_t chunks = threads < most ? threads : most;
  return chunks == 0 ? 1 : chunks;
}

/// Calls body(c, begin, end) for the chunks c = 0 .. chunks - 1 of [0, n) (contiguous, in order),
/// in parallel; body(0, 0, n) on the calling thread when chunks <= 1. See the file comment for what
/// makes a loop's result independent of the thread count.
template <class Body>
void parallel_chunks(std::size_t n, std::size_t chunks, Body&& body) {
  if (chunks <= 1) {
    if (n != 0) body(std::size_t(0), std::size_t(0), n);
    return;
  }
#if defined(MRFLUID_OPENMP)
  std::exception_ptr error;
  std::size_t error_chunk = std::numeric_limits<std::size_t>::max();
#pragma omp parallel num_threads(static_cast <int>(chunks))
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    // The team may be smaller than asked (OMP_THREAD_LIMIT): its threads share the chunks.
    for (std::size_t c = t; c < chunks; c += team) {
      try {
        body(c, chunk_begin(n, c, chunks), chunk_begin(n, c + 1, chunks));
      } catch (...) {
#pragma omp critical(mrfluid_parallel_error)
        {
          if (c < error_chunk) error_chunk = c, error = std::current_exception();
        }
        break;
      }
    }
  }
  if (error) std::rethrow_exception(error);
#else
  for (std::size_t c = 0; c < chunks; ++c) body(c, chunk_begin(n, c, chunks), chunk_begin(n, c + 1, chunks));
#endif
}

/// Calls body(begin, end) on contiguous chunks that cover [0, n), one per thread, in parallel
/// (chunk_count(n, min_chunk) of them; body(0, n) when that is one).
template <class Body>
void parallel_for(std::size_t n, Body&& body, std::size_t min_chunk = 1) {
  parallel_chunks(n, chunk_count(n, min_chunk),
                  [&body](std::size_t, std::size_t begin, std::size_t end) { body(begin, end); });
}

/// Particles below which a thread is not worth its start in a per-particle loop (a few ns each).
inline constexpr std::size_t particles_per_chunk = 2048;
/// Pairs below which a thread is not worth its start in a pair loop (forces, pair geometry).
inline constexpr std::size_t pairs_per_chunk = 2048;

/// One list per chunk of a parallel loop, for chunks that collect a varying number of items: each
/// chunk fills its own list (start), and the lists are joined in chunk order, which is item order
/// for any thread count. Each list sits on its own cache lines: side by side, the threads pushing
/// into them would share the line of their end pointers. Grows only.
template <class T>
class chunk_lists {
 public:
  /// Makes room for `chunks` lists (before the parallel loop).
  void prepare(std::size_t chunks) {
    if (lists_.size() < chunks) lists_.resize(chunks);
    chunks_ = chunks;
  }
  /// Chunk c's list, emptied (on chunk c's thread).
  [[nodiscard]] std::vector<T>& start(std::size_t c) noexcept {
    lists_[c].list.clear();
    return lists_[c].list;
  }
  [[nodiscard]] const std::vector<T>& operator[](std::size_t c) const noexcept { return lists_[c].list; }
  /// Appends the lists to `out`, in chunk order.
  void append_to(std::vector<T>& out) const {
    for (std::size_t c = 0; c < chunks_; ++c)
      out.insert(out.end(), lists_[c].list.begin(), lists_[c].list.end());
  }

 private:
  struct alignas(64) padded {
    std::vector<T> list;
  };
  std::vector<padded> lists_;
  std::size_t chunks_ = 0;
};

/// to[i] = from[i] for every i of `from` (contiguous ranges, e.g. vectors or spans), on threads.
template <class From, class To>
void parallel_copy(const From& from, To&& to) {
  parallel_for(
      from.size(),
      [&](std::size_t b, std::size_t e) {
        const auto first = from.begin() + static_cast<std::ptrdiff_t>(b);
        std::copy(first, first + static_cast<std::ptrdiff_t>(e - b),
                  to.begin() + static_cast<std::ptrdiff_t>(b));
      },
      particles_per_chunk);
}

namespace detail {
/// One item's result in an ordered_pair_results loop (evaluated on threads, used in order after).
template <class T>
struct pair_result {
  T value;
  bool valid;
};
/// The calling thread's buffer of item results (grows only: no allocation once warm).
template <class T>
std::vector<pair_result<T>>& pair_results() {
  thread_local std::vector<pair_result<T>> results;
  return results;
}
/// The serial form of the ordered_*_results loops: value then use, item by item.
template <class T, class Value, class Use>
void results_in_order(std::size_t n, Value& value, Use& use) {
  T out{};
  for (std::size_t k = 0; k < n; ++k)
    if (value(k, out)) use(k, out);
}
}  // namespace detail

/// The one driver of per-pair results that are summed into particles: for k in [0, n),
/// value(k, out) -> bool computes pair k's result into `out` (false: the pair does not act) and
/// use(k, out) adds it. With threads (n of at least two chunks of min_chunk) every
/// value(k, .) runs on a thread into a buffer and use(k, .) afterwards in pair order on the calling
/// thread; serially they alternate. Either way use sees the same results in the same order: the
/// same bits for any thread count. `value` must only read shared data.
template <class T, class Value, class Use>
void ordered_pair_results(std::size_t n, Value&& value, Use&& use, std::size_t min_chunk = pairs_per_chunk) {
  const std::size_t chunks = chunk_count(n, min_chunk);
  if (chunks <= 1) return detail::results_in_order<T>(n, value, use);
  auto& results = detail::pair_results<T>();
  if (results.size() < n) results.resize(n);  // grows only
  parallel_chunks(n, chunks, [&](std::size_t, std::size_t first, std::size_t last) {
    for (std::size_t k = first; k < last; ++k) results[k].valid = value(k, results[k].value);
  });
  for (std::size_t k = 0; k < n; ++k)
    if (results[k].valid) use(k, results[k].value);
}

/// For items k in [0, n) of which few act (walls: the particles touching one), value(k, out) ->
/// bool computes item k's result (false: nothing to add) and use(k, out) adds it, in item order
/// on the calling thread. With threads (chunks of at least min_chunk items) each chunk keeps its
/// acting items in a list of its own; the lists are then used in chunk order, which is item
/// order: the same bits for any thread count. `value` may write item k's own data only.
template <class T, class Value, class Use>
void ordered_sparse_results(std::size_t n, Value&& value, Use&& use,
                            std::size_t min_chunk = particles_per_chunk) {
  const std::size_t chunks = chunk_count(n, min_chunk);
  if (chunks <= 1) return detail::results_in_order<T>(n, value, use);
  struct hit {
    std::size_t k;
    T value;
  };
  thread_local chunk_lists<hit> chunk_hits;  // the caller's (grows only)
  chunk_lists<hit>& hits = chunk_hits;       // the team's threads have their own thread_local
  hits.prepare(chunks);
  parallel_chunks(n, chunks, [&](std::size_t c, std::size_t first, std::size_t last) {
    std::vector<hit>& mine = hits.start(c);
    T out{};
    for (std::size_t k = first; k < last; ++k)
      if (value(k, out)) mine.push_back({k, out});
  });
  for (std::size_t c = 0; c < chunks; ++c)
    for (const hit& h : hits[c]) use(h.k, h.value);
}

/// Items per block of ordered_sum: a fixed block, so the partial sums and their order do not
/// depend on the thread count.
inline constexpr std::size_t sum_block = 512;

/// The sum of body(begin, end) -> T over the fixed blocks [k sum_block, (k + 1) sum_block) of
/// [0, n), the blocks on threads (chunks of at least min_chunk items) and their partial sums
/// added in block order on the calling thread: the same bits for any thread count (serially too).
/// T needs T{} as zero and +=. body may also write per-item results (disjoint items).
template <class T, class Body>
T ordered_sum(std::size_t n, Body&& body, std::size_t min_chunk = particles_per_chunk) {
  const std::size_t blocks = (n + sum_block - 1) / sum_block;
  const auto block_sum = [&](std::size_t k) {
    return body(k * sum_block, k + 1 < blocks ? (k + 1) * sum_block : n);
  };
  const std::size_t chunks = chunk_count(n, min_chunk);
  T total{};
  if (chunks <= 1) {
    for (std::size_t k = 0; k < blocks; ++k) total += block_sum(k);
    return total;
  }
  thread_local std::vector<T> partial_sums;
  partial_sums.resize(blocks);             // grows only once warm
  T* const partial = partial_sums.data();  // the caller's buffer (each thread has its own thread_local)
  parallel_chunks(blocks, chunks < blocks ? chunks : blocks,
                  [&](std::size_t, std::size_t first, std::size_t last) {
                    for (std::size_t k = first; k < last; ++k) partial[k] = block_sum(k);
                  });
  for (std::size_t k = 0; k < blocks; ++k) total += partial[k];
  return total;
}

/// The threads of a parallel_team: this one's number, how many there are, and a barrier.
class team_member {
 public:
  team_member(std::size_t thread, std::size_t size) noexcept : thread_(thread), size_(size) {}
  [[nodiscard]] std::size_t thread() const noexcept { return thread_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  /// Waits until every thread of the team has arrived (memory made visible, as OpenMP's barrier).
  void barrier() const noexcept {
#if defined(MRFLUID_OPENMP)
    if (size_ > 1) {
#pragma omp barrier
    }
#endif
  }
  /// The first of n items this thread takes in an even, contiguous split.
  [[nodiscard]] std::size_t begin(std::size_t n) const noexcept { return chunk_begin(n, thread_, size_); }
  [[nodiscard]] std::size_t end(std::size_t n) const noexcept { return chunk_begin(n, thread_ + 1, size_); }

 private:
  std::size_t thread_, size_;
};

/// Runs body(team_member) once on each of `threads` threads at once (once on the calling thread
/// when threads <= 1), for loops that need barriers between their phases (a coloured sweep). The
/// team may be smaller than asked (OMP_THREAD_LIMIT); the body splits its work by member.size().
/// body must not throw (it would leave the others at a barrier): it is required to be noexcept.
template <class Body>
void parallel_team(std::size_t threads, Body&& body) {
  static_assert(noexcept(body(std::declval<const team_member&>())),
                "parallel_team: the body must be noexcept");
#if defined(MRFLUID_OPENMP)
  if (threads > 1) {
#pragma omp parallel num_threads(static_cast <int>(threads))
    {
      const team_member me(static_cast<std::size_t>(omp_get_thread_num()),
                           static_cast<std::size_t>(omp_get_num_threads()));
      body(me);
    }
    return;
  }
#endif
  (void)threads;
  body(team_member(0, 1));
}

}  // namespace mrfluid
