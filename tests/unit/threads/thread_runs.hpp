// Helpers of the thread tests: run a scene with a given thread count and compare the bytes of
// its checkpoint (every population, particle state, moment, spring and counter).
#pragma once

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <mrfluid/core/parallel.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <string>
#include <vector>

namespace thread_runs {

/// The thread counts the tests compare: 1, 2 and 3 (more threads than this machine's cores too).
inline std::vector<int> counts() {
  return mrfluid::threads_enabled ? std::vector<int>{1, 2, 3} : std::vector<int>{1};
}

inline std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("mrfluid_threads_" + name + ".ckpt");
}

/// A stepper's checkpoint as bytes.
template <class Stepper>
std::string checkpoint_bytes(const Stepper& s, const std::string& name) {
  const auto path = scratch(name);
  s.save_checkpoint(path);
  auto bytes = file_bytes(path);
  std::filesystem::remove(path);
  return bytes;
}

/// A lattice_fluid's state as checkpoint bytes.
template <class Fluid>
std::string fluid_bytes(const Fluid& f, const std::string& name) {
  const auto path = scratch(name);
  mrfluid::checkpoint_writer w;
  f.save(w, "fluid.");
  w.write(path);
  auto bytes = file_bytes(path);
  std::filesystem::remove(path);
  return bytes;
}

/// Checks that run(threads) -> bytes gives the one-thread bytes for every count of counts().
template <class Run>
void same_for_every_thread_count(Run&& run) {
  const std::string serial = run(1);
  for (int t : counts()) {
    CAPTURE(t);
    CHECK(run(t) == serial);
  }
}

}  // namespace thread_runs
