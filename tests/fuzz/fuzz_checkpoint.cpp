// libFuzzer target: checkpoint_reader and every checkpoint load of a small coupled scene
// (fuzz_scene.hpp: lattice_fluid two-lattice and AA, dem_system, magnetic_interaction).
//
// The input is written to a temporary file and opened with checkpoint_reader. Its last 8 bytes
// are first replaced by the FNV-1a checksum of the bytes before them, so that a mutated file is
// not refused by the checksum alone and its lengths, counts, type codes and values reach the
// reader's structure checks and the loaders (the checksum test itself is trivial and covered by
// tests/unit/io/test_checkpoint_corruption.cpp). Each load either restores or is refused with a
// documented exception (io_error, invalid_parameter) leaving the object unchanged (compared byte
// for byte through save()); a restored state is then stepped, which may also throw
// instability_error or solver_divergence. A restored dem_system must keep the invariant its
// constructor and reset() establish (no radius beyond the one that sized its contact list). A crash, a
// sanitizer report, an unchanged-object violation or any other exception is a finding. Built and run by
// scripts/run-fuzzers.sh.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <mrfluid/core/checksum.hpp>
#include <mrfluid/core/errors.hpp>
#include <mrfluid/io/checkpoint.hpp>

#include "fuzz_scene.hpp"

namespace {

const std::string& temp_path() {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("mrfluid_fuzz_checkpoint_" + std::to_string(getpid()) + ".ckpt"))
                                      .string();
  return path;
}

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_checkpoint: %s: %s\n", what, detail.c_str());
  std::abort();
}

// One load: restored (true), or refused with a documented exception and the object unchanged.
template <class T, class Load>
bool try_load(T& object, const char* name, Load&& load) {
  const fuzz::memory_writer before = fuzz::snapshot(object);
  try {
    load(object);
    return true;
  } catch (const mrfluid::io_error& e) {
    if (!(fuzz::snapshot(object) == before))
      finding("refused load changed the object", name + std::string(": ") + e.what());
  } catch (const mrfluid::invalid_parameter& e) {
    if (!(fuzz::snapshot(object) == before))
      finding("refused load changed the object", name + std::string(": ") + e.what());
  }
  return false;
}

// Stepping a restored state: a documented refusal or instability is fine.
template <class Step>
void try_step(Step&& step) {
  try {
    step();
  } catch (const mrfluid::io_error&) {
  } catch (const mrfluid::invalid_parameter&) {
  } catch (const mrfluid::instability_error&) {
  } catch (const mrfluid::solver_divergence&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<char> bytes(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size);
  if (bytes.size() >= 8) {
    mrfluid::detail::fnv1a sum;
    sum.add(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum.hash, 8);
  }
  {
    std::ofstream out(temp_path(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  std::optional<mrfluid::checkpoint_reader> reader;
  try {
    reader.emplace(temp_path());
  } catch (const mrfluid::io_error&) {
    return 0;
  }
  const mrfluid::checkpoint_reader& r = *reader;

  // objects with a state of their own, built once and copied
  static const fuzz::sys_t system0 = [] {
    fuzz::sys_t s = fuzz::make_system();
    s.step(1e-3);
    return s;
  }();
  static const fuzz::magnetism_t magnetism0 = [] {
    fuzz::sys_t s = system0;
    fuzz::magnetism_t m = fuzz::make_magnetism(s);
    m.update(s.particles(), s.box());
    return m;
  }();

  fuzz::fluid_t f(fuzz::fluid_params<fuzz::fluid_t>());
  fuzz::fluid_aa_t g(fuzz::fluid_params<fuzz::fluid_aa_t>());
  f.run(2), g.run(1);
  fuzz::sys_t s = system0;
  fuzz::magnetism_t m = magnetism0;

  const bool f_ok = try_load(f, "fluid (two_lattice)", [&](fuzz::fluid_t& x) { x.load(r, "fluid."); });
  const bool g_ok = try_load(g, "fluid (aa_pattern)", [&](fuzz::fluid_aa_t& x) { x.load(r, "fluid."); });
  const bool s_ok = try_load(s, "dem", [&](fuzz::sys_t& x) { x.load(r, "dem."); });
  const bool m_ok = try_load(m, "magnetism", [&](fuzz::magnetism_t& x) { x.load(r, "magnetism."); });

  if (f_ok) try_step([&] { f.run(2); });
  if (g_ok) try_step([&] { g.run(2); });
  if (s_ok) {
    // the invariant the constructor and reset() establish: no radius beyond what sized the list
    if (!(2 * s.max_radius() <= s.neighbours().cutoff()))
      finding("restored dem_system",
              "R_max = " + std::to_string(s.max_radius()) +
                  " exceeds the contact list's 2 R_max = " + std::to_string(s.neighbours().cutoff()));
    try_step([&] {
      s.step(1e-3);
      if (m_ok) {
        m.update(s.particles(), s.box());
        (void)m.energy(s.particles(), s.box());
      }
      s.step(1e-3);
    });
  }
  return 0;
}
