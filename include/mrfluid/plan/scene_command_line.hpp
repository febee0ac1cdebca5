// The command line of a scene-file driver (CLI11): `--scene FILE` reads a JSON scene
// (plan/scene_file.hpp), every key a driver accepts is also an option `--key value` (or
// `--key-with-hyphens value`) that overrides the file, `--help` lists every key with its meaning
// and unit and exits 0, and an unknown option is refused naming it.
//
//   scene_command_line cli("mr_shear_cell", "An MR shear cell ...",
//   "examples/mr_shear_cell/mr_shear_cell.json"); cli.keys(planner_scene_keys()).key("strain", "total
//   strain", "4"); const auto settings = cli.parse(argc, argv);      // nullopt: help printed or an error if
//   (!settings) return cli.exit_code();            // 0 after --help, 2 after an error
//
// The file is read first and the command line's keys override it, whatever their order. Values are
// checked where they are taken (take_number, take_scene_request), so a bad value from either place
// names its key the same way.
#pragma once

#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mrfluid/plan/scene_file.hpp"

namespace mrfluid {

class scene_command_line {
 public:
  /// default_scene: the file read when --scene is not given (empty: none, the compiled defaults).
  scene_command_line(const std::string& program, const std::string& description,
                     std::string default_scene = {})
      : app_(description, program), scene_(std::move(default_scene)) {
    app_.add_option("--scene", scene_, "the scene file (JSON, SI units) that the other options override")
        ->capture_default_str();
    app_.footer("Every option but --scene is a key of the scene file; the command line overrides the file.");
  }

  // the options' callbacks hold `this`
  scene_command_line(const scene_command_line&) = delete;
  scene_command_line& operator=(const scene_command_line&) = delete;

  /// Accepts `--name value` (and `--name-with-hyphens`): the value replaces the file's.
  scene_command_line& key(const std::string& name, const std::string& help, const std::string& example = {}) {
    std::string names = "--" + name;
    if (std::string hyphens = name; hyphens.find('_') != std::string::npos) {
      for (char& c : hyphens)
        if (c == '_') c = '-';
      names += ",--" + hyphens;
    }
    app_.add_option_function<std::string>(
            names, [this, name](const std::string& v) { given_.emplace_back(name, v); },
            example.empty() ? help : help + " (e.g. " + example + ")")
        ->type_name("VALUE");
    return *this;
  }

  scene_command_line& keys(const std::vector<scene_key>& list) {
    for (const auto& k : list) key(k.name, k.help, k.example);
    return *this;
  }

  /// The parser, for a driver's own flags (e.g. an option that selects another mode).
  [[nodiscard]] CLI::App& app() noexcept { return app_; }

  /// The scene file's settings with the command line's over them; nullopt when the program should
  /// stop (help printed, or an error printed to stderr): return exit_code() then.
  [[nodiscard]] std::optional<scene_settings> parse(int argc, const char* const* argv) {
    for (int a = 1; a < argc; ++a) {  // help first, even before a malformed rest
      const std::string_view k = argv[a];
      if (k == "--help" || k == "-h") {
        std::cout << app_.help();
        exit_code_ = 0;
        return std::nullopt;
      }
    }
    try {
      app_.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      exit_code_ = app_.exit(e) == 0 ? 0 : 2;
      return std::nullopt;
    }
    scene_settings s = scene_.empty() ? scene_settings{} : read_scene_file(scene_);
    for (const auto& [k, v] : given_) s[k] = v;
    return s;
  }

  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }
  /// The scene file that was read (empty: none).
  [[nodiscard]] const std::string& scene_file() const noexcept { return scene_; }

 private:
  CLI::App app_;
  std::string scene_;
  std::vector<std::pair<std::string, std::string>> given_;
  int exit_code_ = 0;
};

}  // namespace mrfluid
