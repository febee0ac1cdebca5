// Downstream use of mrfluid::scene: a JSON scene with a command-line override, planned.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mrfluid/plan/scene_command_line.hpp>

int main() {
  const auto file = std::filesystem::temp_directory_path() / "mrfluid_consumer_scene.json";
  std::ofstream(file) << R"({ "box_x": 48e-6, "box_y": 24e-6, "particles": 16, // a comment
                              "shear_rate": 100, "duration": 1, "duration_in": "strain" })";
  const std::string path = file.string();
  const char* argv[] = {"consumer_scene", "--scene", path.c_str(), "--shear-rate", "250"};
  mrfluid::scene_command_line cli("consumer_scene", "a downstream scene");
  cli.keys(mrfluid::planner_scene_keys());
  auto s = cli.parse(5, argv);
  if (!s) return cli.exit_code();
  const auto r = mrfluid::take_scene_request(*s);
  mrfluid::require_all_used(*s);
  const auto plan = mrfluid::plan_scene(r.scene, r.bounds, r.choices);
  std::printf("consumer_scene: shear rate %.0f 1/s, %zu steps\n", plan.scene.shear_rate, plan.steps);
  return plan.scene.shear_rate == 250 && plan.steps > 0 ? 0 : 1;
}
