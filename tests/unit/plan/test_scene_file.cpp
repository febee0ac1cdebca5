// Scene files (plan/scene_file.hpp) and the chained start (spanning_planned_chains): what a file
// says reaches the planner, a typo or a bad value is refused naming the key, and the chains are
// straight, touching and inside the plates.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "mrfluid/plan/planned_components.hpp"
#include "mrfluid/plan/scene_command_line.hpp"

using namespace mrfluid;

namespace {
std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("scene file: keys reach the planner's scene, bounds and choices; the command line overrides") {
  const auto path = write_file("mrfluid_test.json",
                               "{ // a comment\n"
                               "  \"box_x\": 48e-6, /* another */\n"
                               "  \"box_y\": 2.4e-5,\n"
                               "  \"shear_rate\": 100,\n"
                               "  \"model\": \"fixed\",\n"
                               "  \"hydrodynamics\": \"resolved\",\n"
                               "  \"stokes\": 0.02,\n"
                               "  \"duration_in\": \"strain\",\n"
                               "  \"fluid_start\": \"couette\",\n"
                               "  \"chains\": 3 }\n");
  const std::string file = path.string();
  // the file comes first whatever the order; hyphens and underscores name the same key
  const char* argv[] = {"prog", "--shear_rate", "250", "--scene", file.c_str(), "--field", "2.66e4"};
  scene_command_line cli("prog", "a test");
  cli.keys(planner_scene_keys()).key("chains", "straight chains");
  auto parsed = cli.parse(7, argv);
  REQUIRE(parsed);
  scene_settings s = *parsed;
  const std::size_t chains = take_number<std::size_t>(s, "chains", 1);
  const scene_request r = take_scene_request(s);
  CHECK_NOTHROW(require_all_used(s));
  CHECK(chains == 3);
  CHECK(r.scene.box[0] == 48e-6);  // every digit of the file's number
  CHECK(r.scene.box[1] == 24e-6);
  CHECK(r.scene.shear_rate == 250);  // the command line wins
  CHECK(r.scene.field == 2.66e4);
  CHECK(r.scene.duration_in == duration_unit::strain);
  CHECK(r.bounds.stokes == 0.02);
  CHECK(r.choices.magnetic == magnetic_choice::fixed);
  CHECK(r.choices.hydrodynamics == hydrodynamics_choice::resolved);
  CHECK(r.choices.start_fluid == fluid_start::couette);
  CHECK(r.scene.viscosity == physical_scene{}.viscosity);  // absent keys keep the defaults

  const char* hyphens[] = {"prog", "--scene", file.c_str(), "--shear-rate", "50"};
  scene_command_line cli2("prog", "a test");
  auto h = cli2.keys(planner_scene_keys()).key("chains", "straight chains").parse(5, hyphens);
  REQUIRE(h);
  CHECK(h->at("shear_rate") == "50");
}

TEST_CASE("scene file: written and read back, the same settings; every planner key is taken") {
  scene_settings s;
  for (const auto& k : planner_scene_keys()) s[k.name] = k.example;
  s["out"] = "output/a folder";
  const auto path = std::filesystem::temp_directory_path() / "mrfluid_roundtrip.json";
  write_scene_file(path, s);
  const scene_settings back = read_scene_file(path);
  REQUIRE(back.size() == s.size());
  for (const auto& [key, text] : s) {  // numbers come back as the same double, words as written
    const double v = std::strtod(text.c_str(), nullptr);
    if (v != 0 || text == "0")
      CHECK(std::strtod(back.at(key).c_str(), nullptr) == v);
    else
      CHECK(back.at(key) == text);
  }
  s.erase("out");
  // every documented key is one the planner takes (the list and the parser cannot drift apart)
  (void)take_scene_request(s);
  CHECK(s.empty());
}

TEST_CASE("scene file: bad JSON, a bad value, a bad word, an unknown key or option are refused by name") {
  const auto bad_json = write_file("mrfluid_bad.json", "{ \"box_x\": 1e-5,\n  \"box_y\" 2e-5 }\n");
  CHECK(error_of([&] { (void)read_scene_file(bad_json); }).find("mrfluid_bad.json") != std::string::npos);
  CHECK(error_of([&] { (void)read_scene_file(bad_json); }).find("line 2") != std::string::npos);
  const auto nested = write_file("mrfluid_nested.json", "{ \"box\": [1e-5, 2e-5] }");
  CHECK(error_of([&] { (void)read_scene_file(nested); }).find("'box'") != std::string::npos);
  // found by fuzz_scene_file: a number beyond double's range is the JSON library's out_of_range
  const auto huge = write_file("mrfluid_huge.json", "{ \"box_x\": 888e97000 }");
  CHECK_THROWS_AS((void)read_scene_file(huge), invalid_parameter);
  const auto list = write_file("mrfluid_list.json", "[1, 2]");
  CHECK_THROWS_AS((void)read_scene_file(list), invalid_parameter);
  CHECK_THROWS_AS((void)read_scene_file("/nonexistent/mrfluid.json"), io_error);

  scene_settings s{{"viscosity", "0.1Pa"}};
  CHECK(error_of([&] { (void)take_scene_request(s); }).find("viscosity") != std::string::npos);
  scene_settings n{{"chains", "-2"}};
  CHECK(error_of([&] { (void)take_number<std::size_t>(n, "chains", 1); }).find("chains") !=
        std::string::npos);
  scene_settings w{{"model", "mutal"}};
  CHECK(error_of([&] { (void)take_scene_request(w); }).find("mutal") != std::string::npos);
  scene_settings fs{{"fluid_start", "linear"}};
  CHECK(error_of([&] { (void)take_scene_request(fs); }).find("fluid_start = 'linear'") != std::string::npos);
  scene_settings typo{{"sheer_rate", "100"}};
  (void)take_scene_request(typo);
  CHECK(error_of([&] { require_all_used(typo); }).find("sheer_rate") != std::string::npos);

  // an unknown option and a lone key stop the parse with exit code 2 (CLI11 names them on stderr)
  const char* unknown[] = {"prog", "--sheer_rate", "100"};
  scene_command_line c1("prog", "a test");
  CHECK_FALSE(c1.keys(planner_scene_keys()).parse(3, unknown));
  CHECK(c1.exit_code() == 2);
  const char* lone[] = {"prog", "--field"};
  scene_command_line c2("prog", "a test");
  CHECK_FALSE(c2.keys(planner_scene_keys()).parse(2, lone));
  CHECK(c2.exit_code() == 2);
}

TEST_CASE("chained start: straight chains of touching spheres from plate to plate, evenly spaced") {
  physical_scene sc;
  sc.box = {48e-6, 24e-6, 0};  // W = 16 R: 8 spheres per chain
  sc.shear_rate = 100;
  sc.duration = 1;
  sc.duration_in = duration_unit::strain;
  sc.typical_separation = 2 * sc.radius;
  REQUIRE(particles_per_spanning_chain(sc) == 8);
  sc.particles = 3 * 8;
  plan_choices c;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.magnetic = magnetic_choice::mutual;
  const auto plan = plan_scene(sc, {}, c);
  const auto p = spanning_planned_chains<2>(plan, 3);
  REQUIRE(p.size() == 24);
  const double R = sc.radius;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t chain = i / 8, k = i % 8;
    CHECK(p.position[i].x() == doctest::Approx(sc.box[0] * (double(chain) + 0.5) / 3));
    CHECK(p.position[i].y() == doctest::Approx(R + 2 * R * double(k)));  // touching, the first and
    CHECK(p.position[i].y() - R >= -1e-18);                              // the last on the plates
    CHECK(p.position[i].y() + R <= sc.box[1] * (1 + 1e-12));
    CHECK(p.mass[i] == doctest::Approx(plan.particle_density * 4.0 / 3.0 * std::numbers::pi * R * R * R));
  }
  CHECK(error_of([&] { (void)spanning_planned_chains<2>(plan, 2); }).find("3 x 8") == std::string::npos);
  CHECK(error_of([&] { (void)spanning_planned_chains<2>(plan, 2); }).find("2 x 8 = 16") != std::string::npos);
}

TEST_CASE("scene file: --help or -h anywhere prints the usage and asks for exit code 0") {
  const char* late[] = {"prog", "--strain", "2", "-h"};
  const char* early[] = {"prog", "--help", "--strain"};  // before the malformed rest is parsed
  for (auto* argv : {late, early}) {
    scene_command_line cli("prog", "a test");
    CHECK_FALSE(cli.key("strain", "total strain").parse(argv == late ? 4 : 3, argv));
    CHECK(cli.exit_code() == 0);
  }
}
