// Running a driver's plot scripts (python3 + matplotlib) on its output folder, without a shell:
// the script is found beside the program, not in the working directory, and a missing python3 or
// matplotlib is reported once instead of being skipped in silence.
//
//   plot_scripts plots(argv[0]);                      // finds the scripts folder once
//   plots.run("plot_shear_cell.py", {out_dir});       // false (and one note on stderr) when it cannot
//
// Where the scripts are looked for, in order: $MRFLUID_SCRIPTS; the folder the build compiled in
// (MRFLUID_SCRIPT_DIR, the source tree's scripts/); ../share/mrfluid/scripts and ../../scripts
// beside the running program (an installed tree and a build folder inside the source tree). The
// interpreter is /usr/bin/python3 (Debian's, with python3-matplotlib) or python3 on the PATH.
// Arguments go to the child as they are (posix_spawnp, no shell), so any path works unquoted.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

extern char** environ;  // NOLINT: POSIX, for posix_spawnp

namespace mrfluid {

class plot_scripts {
 public:
  /// program: argv[0] (used only when /proc/self/exe is not readable).
  explicit plot_scripts(const char* program = nullptr) {
    std::error_code ec;
    std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec && program) exe = std::filesystem::absolute(program, ec);
    std::vector<std::filesystem::path> candidates;
    if (const char* env = std::getenv("MRFLUID_SCRIPTS")) candidates.emplace_back(env);
#ifdef MRFLUID_SCRIPT_DIR
    candidates.emplace_back(MRFLUID_SCRIPT_DIR);
#endif
    if (!exe.empty()) {
      candidates.push_back(exe.parent_path() / ".." / "share" / "mrfluid" / "scripts");
      candidates.push_back(exe.parent_path() / ".." / ".." / "scripts");
    }
    for (const auto& c : candidates)
      if (std::filesystem::is_directory(c, ec)) {
        folder_ = c;
        break;
      }
    python_ = std::filesystem::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
  }

  /// The folder the scripts were found in (empty: none).
  [[nodiscard]] const std::filesystem::path& folder() const noexcept { return folder_; }

  /// Runs python3 <folder>/<script> args...; true when it ran and exited 0. The first failure to
  /// find the script, python3 or matplotlib is reported on stderr; later calls stay quiet.
  bool run(const std::string& script, const std::vector<std::string>& args) {
    if (!usable()) return false;
    const std::filesystem::path path = folder_ / script;
    if (!std::filesystem::exists(path)) return note("plot script " + path.string() + " not found");
    std::vector<std::string> argv{python_, path.string()};
    argv.insert(argv.end(), args.begin(), args.end());
    if (spawn(argv, STDOUT_FILENO) != 0) {  // its messages (why it failed) stay on stderr
      std::fprintf(stderr, "  (%s failed; the data files are written)\n", script.c_str());
      return false;
    }
    return true;
  }

 private:
  bool usable() {
    if (checked_) return usable_;
    checked_ = true;
    if (folder_.empty()) return note("no scripts folder found (set MRFLUID_SCRIPTS)");
    if (spawn({python_, "-c", "import matplotlib"}, STDERR_FILENO) != 0)  // no traceback
      return note(python_ + " with matplotlib not found (Debian: apt-get install python3-matplotlib)");
    return usable_ = true;
  }

  bool note(const std::string& why) {
    if (!noted_) std::fprintf(stderr, "  plots skipped: %s; the data files are written\n", why.c_str());
    noted_ = true;
    return false;
  }

  // The child's exit status, or -1 when it could not be started; `silenced` goes to /dev/null.
  static int spawn(const std::vector<std::string>& args, int silenced) {
    std::fflush(stdout);  // the child writes to the same streams
    std::fflush(stderr);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));  // NOLINT: POSIX API
    argv.push_back(nullptr);
    posix_spawn_file_actions_t quiet;
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, silenced, "/dev/null", O_WRONLY, 0);
    pid_t pid{};
    const int rc = posix_spawnp(&pid, argv[0], &quiet, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&quiet);
    if (rc != 0) return -1;
    int status = 0;
    if (waitpid(pid, &status, 0) < 0) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::filesystem::path folder_;
  std::string python_;
  bool checked_ = false, usable_ = false, noted_ = false;
};

}  // namespace mrfluid
