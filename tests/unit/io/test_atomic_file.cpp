// Issue 16: atomic_ofstream (io/atomic_file.hpp) writes to "<path>.tmp" and renames on commit();
// without commit() the temporary file is removed and the previous file is left as it was.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include <mrfluid/io/atomic_file.hpp>

namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_CASE("atomic_ofstream: written under the temporary name, renamed on commit") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_atomic.csv";
  const fs::path tmp = path.string() + ".tmp";
  fs::remove(path);
  {
    mrfluid::atomic_ofstream f(path);
    CHECK(f.temporary_path() == tmp);
    f << "a,b\n1,2\n";
    f.flush();
    CHECK(fs::exists(tmp));
    CHECK_FALSE(fs::exists(path));  // not under its name before commit()
    f.commit();
    CHECK(f.committed());
    CHECK_NOTHROW(f.commit());  // a second commit does nothing
  }
  CHECK(slurp(path) == "a,b\n1,2\n");
  CHECK_FALSE(fs::exists(tmp));
  fs::remove(path);
}

TEST_CASE("atomic_ofstream: without commit (an interrupted run) the old file stays, no temporary") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_atomic_old.csv";
  const fs::path tmp = path.string() + ".tmp";
  std::ofstream(path) << "old,complete\n";
  try {
    mrfluid::atomic_ofstream f(path);
    f << "new,half";
    throw std::runtime_error("interrupted");
  } catch (const std::runtime_error&) {
  }
  CHECK(slurp(path) == "old,complete\n");
  CHECK_FALSE(fs::exists(tmp));
  fs::remove(path);
}

TEST_CASE("atomic_ofstream: open and rename failures throw io_error naming the file") {
  const fs::path missing = fs::temp_directory_path() / "mrfluid_no_such_dir" / "out.csv";
  CHECK_THROWS_WITH_AS(mrfluid::atomic_ofstream{missing}, doctest::Contains("out.csv"), mrfluid::io_error);
  // the target is a non-empty directory: the rename fails, the temporary file is removed
  const fs::path dir = fs::temp_directory_path() / "mrfluid_test_atomic_dir";
  fs::create_directories(dir / "inside");
  const fs::path tmp = dir.string() + ".tmp";
  {
    mrfluid::atomic_ofstream f(dir);
    f << "x\n";
    CHECK_THROWS_WITH_AS(f.commit(), doctest::Contains("cannot rename"), mrfluid::io_error);
  }
  CHECK_FALSE(fs::exists(tmp));
  CHECK(fs::is_directory(dir / "inside"));
  fs::remove_all(dir);
}
