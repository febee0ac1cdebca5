// An output file stream that never leaves a half-written file under its name: it writes to
// "<path>.tmp" and renames that over <path> on commit(); destroyed without commit() (an exception,
// an early return) it removes the temporary file and leaves whatever was at <path> as it was.
// What checkpoints, VTK files and two-sphere tables do internally, for the CSV and text outputs
// of a driver:
//
//   mrfluid::atomic_ofstream csv(out / "stress.csv");   // throws io_error if it cannot be opened
//   csv << "time_s,stress_Pa\n";
//   ...
//   csv.commit();                                       // complete on disk under its name
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

class atomic_ofstream : public std::ofstream {
 public:
  /// Opens "<path>.tmp" (truncated); throws io_error naming both paths when it cannot.
  explicit atomic_ofstream(const std::filesystem::path& path, std::ios::openmode mode = std::ios::out)
      : path_(path), tmp_(path.string() + ".tmp") {
    open(tmp_, mode | std::ios::out | std::ios::trunc);
    if (!is_open())
      throw io_error("mrfluid: cannot open '" + path_.string() + "' for writing (temporary file '" +
                     tmp_.string() + "')");
  }
  atomic_ofstream(const atomic_ofstream&) = delete;
  atomic_ofstream& operator=(const atomic_ofstream&) = delete;

  /// Not committed: the temporary file is removed, <path> is left as it was.
  ~atomic_ofstream() override {
    if (committed_) return;
    close();
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
  }

  /// Flushes and closes the stream, then renames the temporary file over <path>. Throws io_error
  /// (and removes the temporary file) when a write failed or the rename fails. The stream is
  /// closed afterwards; a second commit() does nothing.
  void commit() {
    if (committed_) return;
    flush();
    const bool written = !fail();
    close();
    std::error_code ec;
    if (written && !fail()) std::filesystem::rename(tmp_, path_, ec);
    if (!written || fail() || ec) {
      std::error_code ignored;
      std::filesystem::remove(tmp_, ignored);
      committed_ = true;  // nothing left to remove
      throw io_error(!ec ? "mrfluid: writing '" + path_.string() + "' (temporary file '" + tmp_.string() +
                               "') failed"
                         : "mrfluid: cannot rename '" + tmp_.string() + "' to '" + path_.string() +
                               "': " + ec.message());
    }
    committed_ = true;
  }

  [[nodiscard]] bool committed() const noexcept { return committed_; }
  /// The final name, and the temporary name written until commit().
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] const std::filesystem::path& temporary_path() const noexcept { return tmp_; }

 private:
  std::filesystem::path path_, tmp_;
  bool committed_ = false;
};

}  // namespace mrfluid
