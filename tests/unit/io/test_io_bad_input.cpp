// Issue 16, io: sizes that overflow, crafted checkpoint lengths, output written atomically.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <mrfluid/core/checksum.hpp>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/io/vtk.hpp>

namespace fs = std::filesystem;

namespace {
constexpr std::size_t huge = std::numeric_limits<std::size_t>::max() / 2;

// A checkpoint with one section whose header is written by hand, checksum valid.
void write_crafted(const fs::path& path, std::uint64_t sections, std::uint32_t name_length,
                   std::uint32_t type, std::uint64_t count, std::size_t payload) {
  std::vector<char> b;
  auto put = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    b.insert(b.end(), c, c + n);
  };
  put("MRFCKPT1", 8);
  const std::uint32_t version = mrfluid::checkpoint_format_version, order = 0x01020304u;
  put(&version, 4), put(&order, 4), put(&sections, 8), put(&name_length, 4);
  put("ab", std::min<std::size_t>(name_length, 2));
  put(&type, 4), put(&count, 8);
  b.insert(b.end(), payload, '\0');
  mrfluid::detail::fnv1a sum;
  sum.add(b.data(), b.size());
  put(&sum.hash, 8);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
}
}  // namespace

TEST_CASE("bad input, io: VTK sizes that overflow are refused before allocating, naming the extent") {
  CHECK_THROWS_WITH_AS(mrfluid::vtk_image({huge, 4, 1}), doctest::Contains("points"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(mrfluid::vtk_image({std::size_t(1) << 40, std::size_t(1) << 30, 1}),
                       doctest::Contains("overflows"), mrfluid::invalid_parameter);
  // a count that does not overflow but would not fit in memory: refused with the bytes needed
  CHECK_THROWS_WITH_AS(
      mrfluid::vtk_points(std::size_t(1) << 50, [](std::size_t) { return Eigen::Vector2d(0, 0); }),
      doctest::Contains("bytes"), mrfluid::invalid_parameter);
  // a small image still works
  mrfluid::vtk_image ok({2, 2, 1});
  CHECK(ok.size() == 4);
}

TEST_CASE("bad input, io: crafted checkpoint lengths are refused (io_error naming the section)") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_crafted.ckpt";
  // a count whose byte size overflows size_t (count * 8 wraps to a small number)
  write_crafted(path, 1, 2, 2, (std::uint64_t(1) << 61) + 1, 8);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("section 'ab'"),
                       mrfluid::io_error);
  // a count larger than the file
  write_crafted(path, 1, 2, 2, 1000, 8);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("bytes left"), mrfluid::io_error);
  // a name length of 4 GiB (would allocate before reading)
  write_crafted(path, 1, 0xffffffffu, 2, 1, 8);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("name length"), mrfluid::io_error);
  // a section count the file cannot hold
  write_crafted(path, std::uint64_t(1) << 60, 2, 2, 1, 8);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("section count"),
                       mrfluid::io_error);
  // an unknown type code
  write_crafted(path, 1, 2, 99, 1, 8);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("type code 99"),
                       mrfluid::io_error);
  // bytes after the last section
  write_crafted(path, 1, 2, 2, 1, 16);
  CHECK_THROWS_WITH_AS(mrfluid::checkpoint_reader{path}, doctest::Contains("after the last section"),
                       mrfluid::io_error);
  // the well-formed file reads, and a section read with another length is refused naming both
  write_crafted(path, 1, 2, 2, 1, 8);
  const mrfluid::checkpoint_reader r(path);
  std::vector<double> two(2);
  CHECK_THROWS_WITH_AS(r.read("ab", std::span<double>(two)),
                       doctest::Contains("'ab' holds 1 values, expected 2"), mrfluid::io_error);
  fs::remove(path);
}

TEST_CASE("output files: VTK and checkpoints are written to a temporary name and renamed") {
  const fs::path dir = fs::temp_directory_path() / "mrfluid_test_atomic";
  fs::create_directories(dir);
  const fs::path vti = dir / "a.vti", ckpt = dir / "a.ckpt";
  mrfluid::vtk_image img({2, 2, 1});
  img.add_scalar("s", std::vector<double>{1, 2, 3, 4});
  img.write(vti);
  mrfluid::checkpoint_writer w;
  w.add_scalar("x", 1.0);
  w.write(ckpt);
  CHECK(fs::exists(vti));
  CHECK(fs::exists(ckpt));
  CHECK_FALSE(fs::exists(vti.string() + ".tmp"));
  CHECK_FALSE(fs::exists(ckpt.string() + ".tmp"));
  // a failed write (the target is a directory: the rename fails) leaves no temporary file behind
  const fs::path blocked = dir / "blocked";
  fs::create_directories(blocked / "inside");
  CHECK_THROWS_AS(img.write(blocked), mrfluid::io_error);
  CHECK_THROWS_AS(w.write(blocked), mrfluid::io_error);
  CHECK_FALSE(fs::exists(blocked.string() + ".tmp"));
  fs::remove_all(blocked);
  fs::remove(ckpt);  // a.vti stays: unit_io_vtk_readback reads it with VTK
}
