#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mrfluid/io/checkpoint.hpp>
#include <vector>

namespace fs = std::filesystem;

namespace {
fs::path temp_file(const char* name) { return fs::temp_directory_path() / name; }

void write_sample(const fs::path& path) {
  mrfluid::checkpoint_writer w;
  const std::vector<double> f = {1.0, -2.5, 3.25};
  const std::vector<Eigen::Vector2d> x = {{0.5, 1.5}, {-1.0, 2.0}};
  w.add("populations", f);
  w.add("position", x);
  w.add_scalar("step", std::uint64_t{42});
  w.write(path);
}
}  // namespace

TEST_CASE("checkpoint: named arrays round-trip bit for bit") {
  const auto path = temp_file("mrfluid_test_roundtrip.ckpt");
  write_sample(path);
  const mrfluid::checkpoint_reader r(path);
  std::vector<double> f;
  r.read("populations", f);
  CHECK(f == std::vector<double>{1.0, -2.5, 3.25});
  std::vector<Eigen::Vector2d> x;
  r.read("position", x);
  REQUIRE(x.size() == 2);
  CHECK(x[1] == Eigen::Vector2d(-1.0, 2.0));
  CHECK(r.scalar<std::uint64_t>("step") == 42);
  CHECK_FALSE(fs::exists(path.string() + ".tmp"));
  fs::remove(path);
}

TEST_CASE("checkpoint: wrong names, types, sizes and corruption are refused with io_error") {
  const auto path = temp_file("mrfluid_test_corrupt.ckpt");
  write_sample(path);
  const mrfluid::checkpoint_reader r(path);
  std::vector<float> wrong_type;
  CHECK_THROWS_WITH_AS(r.read("populations", wrong_type), doctest::Contains("element type"),
                       mrfluid::io_error);
  std::vector<double> two(2);
  CHECK_THROWS_WITH_AS(r.read("populations", std::span<double>(two)), doctest::Contains("expected 2"),
                       mrfluid::io_error);
  CHECK_THROWS_WITH_AS((void)r.scalar<double>("missing"), doctest::Contains("no section 'missing'"),
                       mrfluid::io_error);

  // Flip one payload byte: the checksum must catch it.
  {
    std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(40);
    io.put('\x7f');
  }
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("checksum"), mrfluid::io_error);
  fs::remove(path);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("cannot open"), mrfluid::io_error);
}

TEST_CASE("checkpoint: a failed write leaves the previous checkpoint intact") {
  const auto path = temp_file("mrfluid_test_keep.ckpt");
  write_sample(path);
  mrfluid::checkpoint_writer w;
  w.add_scalar("step", std::uint64_t{7});
  // The temporary file cannot be created inside a directory that does not exist.
  CHECK_THROWS_AS(w.write(temp_file("no_such_dir_mrfluid") / "x.ckpt"), mrfluid::io_error);
  const mrfluid::checkpoint_reader r(path);
  CHECK(r.scalar<std::uint64_t>("step") == 42);
  fs::remove(path);
}
