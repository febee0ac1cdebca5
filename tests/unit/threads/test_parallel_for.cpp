// core/parallel.hpp: the chunks cover the range once, in order; the thread count is honoured; the
// exception a loop rethrows is the one a serial loop would have thrown first.
#include <doctest/doctest.h>

#include <atomic>
#include <mrfluid/core/parallel.hpp>
#include <stdexcept>
#include <string>
#include <vector>

using namespace mrfluid;

TEST_CASE("threads: chunks cover [0, n) once, contiguous and in order, for any chunk count") {
  for (std::size_t n : {0u, 1u, 7u, 100u, 1001u}) {
    for (std::size_t chunks : {1u, 2u, 3u, 8u}) {
      std::size_t at = 0;
      for (std::size_t c = 0; c < chunks; ++c) {
        CHECK(chunk_begin(n, c, chunks) == at);
        at = chunk_begin(n, c + 1, chunks);
      }
      CHECK(at == n);
    }
  }
}

TEST_CASE("threads: parallel_for visits every item exactly once with 1, 2 and 3 threads") {
  for (int threads : {1, 2, 3}) {
    if (!threads_enabled && threads > 1) break;
    const thread_count_scope scope(threads);
    CHECK(thread_count() == threads);
    std::vector<int> seen(10007, 0);
    std::atomic<int> calls{0};
    parallel_for(seen.size(), [&](std::size_t b, std::size_t e) {
      ++calls;
      for (std::size_t k = b; k < e; ++k) ++seen[k];
    });
    for (int s : seen) REQUIRE(s == 1);
    CHECK(calls.load() == threads);  // one chunk per thread
    // Below the minimum chunk the loop runs on one chunk (the serial code).
    calls = 0;
    parallel_for(
        seen.size(), [&](std::size_t, std::size_t) { ++calls; }, seen.size());
    CHECK(calls.load() == 1);
  }
}

TEST_CASE("threads: the exception of the lowest failing chunk is rethrown, as a serial loop would") {
  for (int threads : {1, 2, 3}) {
    if (!threads_enabled && threads > 1) break;
    const thread_count_scope scope(threads);
    // Items 500 and 9000 fail: a serial loop stops at 500 first.
    try {
      parallel_for(10000, [](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k)
          if (k == 500 || k == 9000) throw std::runtime_error("item " + std::to_string(k));
      });
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "item 500");
    }
  }
}

TEST_CASE("threads: a thread count below one is refused naming the parameter") {
  CHECK_THROWS_WITH_AS(set_thread_count(0), doctest::Contains("threads"), invalid_parameter);
  if (!threads_enabled) CHECK_THROWS_AS(set_thread_count(2), invalid_parameter);
}
