// libFuzzer target: scene files (plan/scene_file.hpp) from reading to the plan.
//
// The input is written to a temporary file, read as a JSON scene, its planner keys taken and the
// scene planned. Each stage either succeeds or throws one of the library's named errors
// (invalid_parameter for bad JSON, values and keys; io_error); a crash, a sanitizer report or any
// other exception (a JSON library error leaking through, std::out_of_range, ...) is a finding. A
// read scene is also written back and read again: the same keys must come back. Built and run by
// scripts/run-fuzzers.sh; the seed corpus is the examples' scene files.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <mrfluid/core/errors.hpp>
#include <mrfluid/plan/scene_file.hpp>

namespace {

std::string temp_path(const char* what) {
  return (std::filesystem::temp_directory_path() /
          ("mrfluid_fuzz_scene_" + std::to_string(getpid()) + what + ".json"))
      .string();
}

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_scene_file: %s\n", what.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string in = temp_path("_in"), back = temp_path("_back");
  {
    std::ofstream out(in, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    mrfluid::scene_settings s = mrfluid::read_scene_file(in);
    mrfluid::write_scene_file(back, s);
    const mrfluid::scene_settings again = mrfluid::read_scene_file(back);
    if (again.size() != s.size()) finding("a written scene reads back with other keys");
    for (const auto& [key, value] : s)
      if (!again.count(key)) finding("key '" + key + "' lost when written back");
    const mrfluid::scene_request r = mrfluid::take_scene_request(s);
    (void)mrfluid::plan_scene(r.scene, r.bounds, r.choices);
  } catch (const mrfluid::invalid_parameter&) {
  } catch (const mrfluid::io_error&) {
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception: ") + e.what());
  }
  return 0;
}
