// Issue 16: a checkpoint corrupted byte by byte is either restored exactly or refused (io_error or
// invalid_parameter), never a crash and never a partial restore. Two passes over every byte of a
// small file holding a fluid and a DEM system: (1) the byte flipped as on disk (the checksum
// refuses it), (2) the byte flipped and the checksum recomputed, so that the structure itself
// (lengths, counts, type codes, values) reaches the loaders. Also run under ASan/UBSan
// (scripts/run-sanitizers.sh).
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <mrfluid/core/checksum.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/fluid.hpp>

namespace fs = std::filesystem;
using v2 = Eigen::Vector2d;
using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9>;
using law_t = mrfluid::linear_spring_dashpot<>;
using sys_t = mrfluid::dem_system<2, law_t, mrfluid::velocity_verlet>;

namespace {
const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, false});
const law_t law({.stiffness = 10.0});

fluid_t::params fluid_params() {
  fluid_t::params p;
  p.extent = {3, 2};
  p.tau = 0.8;
  p.body_force = {1e-5, 0.0};
  return p;
}
sys_t make_system() {
  mrfluid::particle_set<2> p;
  p.add(v2(1, 1), 0.5, 1.0);
  p.add(v2(1.98, 1), 0.5, 1.0);
  return sys_t(p, box, law);
}

std::vector<char> read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_all(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}
void fix_checksum(std::vector<char>& bytes) {
  mrfluid::detail::fnv1a sum;
  sum.add(bytes.data(), bytes.size() - 8);
  std::memcpy(bytes.data() + bytes.size() - 8, &sum.hash, 8);
}

// Everything a restore changes, as bytes (so NaN compares equal to itself).
template <class T>
std::vector<char> snapshot(const T& object) {
  mrfluid::checkpoint_writer w;
  object.save(w, "x.");
  const fs::path tmp = fs::temp_directory_path() / "mrfluid_test_corruption_snapshot.ckpt";
  w.write(tmp);
  auto bytes = read_all(tmp);
  fs::remove(tmp);
  return bytes;
}

struct outcome {
  int restored = 0, refused = 0;
};

// One load into `object`: restored, or refused with the object unchanged.
template <class T, class Load>
void check_load(T& object, Load&& load, outcome& out) {
  const auto mine = snapshot(object);
  try {
    load(object);
    ++out.restored;
  } catch (const mrfluid::io_error&) {
    ++out.refused;
    CHECK(snapshot(object) == mine);
  } catch (const mrfluid::invalid_parameter&) {
    ++out.refused;
    CHECK(snapshot(object) == mine);
  }
}

// Loads `bytes` into a fresh fluid and a fresh system (each with a state of its own first).
void try_load(const fs::path& path, const std::vector<char>& bytes, outcome& out) {
  write_all(path, bytes);
  fluid_t f(fluid_params());
  sys_t s = make_system();
  f.run(2), s.step(1e-3);
  std::optional<mrfluid::checkpoint_reader> r;
  try {
    r.emplace(path);
  } catch (const mrfluid::io_error&) {
    ++out.refused;
    return;
  }
  outcome fo, so;
  check_load(
      f, [&](fluid_t& x) { x.load(*r, "fluid."); }, fo);
  check_load(
      s, [&](sys_t& x) { x.load(*r, "dem."); }, so);
  if (fo.refused + so.refused > 0) {
    ++out.refused;
  } else {
    ++out.restored;
  }
  try {  // a restored state steps, or refuses with an exception naming the cause: never a crash
    f.run(1), s.step(1e-3);
  } catch (const std::exception&) {
  }
}
}  // namespace

TEST_CASE("checkpoint corruption: every byte flipped is refused or restores exactly, no crash") {
  const fs::path good = fs::temp_directory_path() / "mrfluid_test_corruption_good.ckpt";
  const fs::path bad = fs::temp_directory_path() / "mrfluid_test_corruption_bad.ckpt";
  fluid_t f(fluid_params());
  sys_t s = make_system();
  f.run(3), s.step(1e-3), s.step(1e-3);
  {
    mrfluid::checkpoint_writer w;
    f.save(w, "fluid.");
    s.save(w, "dem.");
    w.write(good);
  }
  const std::vector<char> original = read_all(good);
  const std::vector<char> before_f = snapshot(f), before_s = snapshot(s);
  REQUIRE(original.size() > 100);
  REQUIRE(original.size() < 8000);

  SUBCASE("the unmodified file restores exactly") {
    outcome o;
    try_load(bad, original, o);
    CHECK(o.restored == 1);
    fluid_t g(fluid_params());
    sys_t t = make_system();
    const mrfluid::checkpoint_reader r(good);
    g.load(r, "fluid."), t.load(r, "dem.");
    CHECK(snapshot(g) == before_f);
    CHECK(snapshot(t) == before_s);
  }
  SUBCASE("as on disk: the checksum refuses every flipped byte") {
    outcome o;
    for (std::size_t k = 0; k < original.size(); ++k) {
      auto bytes = original;
      bytes[k] = char(bytes[k] ^ 0x5a);
      try_load(bad, bytes, o);
    }
    CHECK(o.refused == int(original.size()));
  }
  SUBCASE("checksum recomputed: the loaders check every length and value themselves") {
    outcome o;
    for (std::size_t k = 0; k + 8 < original.size(); ++k) {
      for (const int mask : {0x01, 0xff}) {
        auto bytes = original;
        bytes[k] = static_cast<char>(static_cast<unsigned char>(bytes[k]) ^ static_cast<unsigned char>(mask));
        fix_checksum(bytes);
        try_load(bad, bytes, o);
      }
    }
    MESSAGE("restored " << o.restored << ", refused " << o.refused);
    CHECK(o.refused > 0);
    CHECK(o.restored + o.refused == int(2 * (original.size() - 8)));
  }
  SUBCASE("truncated at every length: refused") {
    outcome o;
    for (std::size_t n = 0; n < original.size(); ++n) {
      try_load(bad, std::vector<char>(original.begin(), original.begin() + std::ptrdiff_t(n)), o);
    }
    CHECK(o.refused == int(original.size()));
  }
  fs::remove(good);
  fs::remove(bad);
}

// Found with the invariant check of tests/fuzz/fuzz_checkpoint.cpp: a checkpoint whose radii
// exceed the largest radius this system was built with (which sized its contact list) used to be
// restored, and contacts beyond the list's range were then missed; reset() already refused it.
TEST_CASE("checkpoint: a radius larger than at construction is refused, the system unchanged") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_corruption_radius.ckpt";
  mrfluid::particle_set<2> big;
  big.add(v2(1, 1), 0.6, 1.0);
  big.add(v2(2.2, 1), 0.6, 1.0);
  const sys_t larger(big, box, law);
  {
    mrfluid::checkpoint_writer w;
    larger.save(w, "dem.");
    w.write(path);
  }
  sys_t s = make_system();
  s.step(1e-3);
  const auto before = snapshot(s);
  const mrfluid::checkpoint_reader r(path);
  CHECK_THROWS_WITH_AS(s.load(r, "dem."), doctest::Contains("dem.particles.radius (max) = 0.6"),
                       mrfluid::invalid_parameter);
  CHECK(snapshot(s) == before);
  CHECK(2 * s.max_radius() <= s.neighbours().cutoff());
  fs::remove(path);
}
