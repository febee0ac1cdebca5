// The magnetic model a plan names, built by with_planned_magnet, and the two-sphere table cache.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>

#include "mrfluid/plan/planned_magnet.hpp"
#include "pair_scene.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;

namespace {

scene_plan plan_with(magnetic_choice m, double mu_r = 2000) {
  physical_scene s = test::pair_scene();
  s.permeability_ratio = mu_r;
  plan_choices c;
  c.magnetic = m;
  c.hydrodynamics = hydrodynamics_choice::free_draining;
  return plan_scene(s, {}, c);
}

template <class Expected>
void check_model(magnetic_choice m, const planned_magnet_options& o) {
  const scene_plan plan = plan_with(m, 5.0);  // mu_r = 5: the tabulated models' table builds in 0.1 s
  const bool built = with_planned_magnet<2>(plan, o, [&](auto magnet) {
    CHECK(std::is_same_v<decltype(magnet), Expected>);
    // the tabulated models hold the contact force at the gap the planner sized the contact for
    if constexpr (requires { magnet.parameters().contact_gap; })
      CHECK(magnet.parameters().contact_gap == plan.scene.closest_gap);
    // the interaction range is the options' r_c
    return magnet.cutoff(test::pair_particles(plan)) == doctest::Approx(o.cutoff_radii * plan.scene.radius);
  });
  CHECK(built);
}

}  // namespace

TEST_CASE("planned magnet: the model of plan.magnetic, with the options' interaction range") {
  planned_magnet_options o;
  o.cutoff_radii = 6;
  o.table_file = "";  // build, do not save
  check_model<fixed_dipole<2>>(magnetic_choice::fixed, o);
  check_model<mutual_dipole<2>>(magnetic_choice::mutual, o);
  check_model<cutoff_tabulated<2>>(magnetic_choice::tabulated, o);
  check_model<cutoff_tabulated<2, double, mutual_moments<>>>(magnetic_choice::tabulated_mutual, o);
  o.cutoff_radii = 2;
  CHECK_THROWS_WITH_AS(check_model<fixed_dipole<2>>(magnetic_choice::fixed, o),
                       doctest::Contains("cutoff_radii"), invalid_parameter);
}

TEST_CASE("planned magnet: the smooth switch and the predictor reach the fixed and mutual models") {
  planned_magnet_options o;
  o.switch_start = 0.75;
  o.predictor_order = 3;
  o.table_file = "";
  const scene_plan fixed = plan_with(magnetic_choice::fixed, 5.0),
                   mutual = plan_with(magnetic_choice::mutual, 5.0);
  // (the lambda is instantiated for every model with_planned_magnet can build; only these run)
  CHECK(with_planned_magnet<2>(fixed, o, [](auto m) {
    if constexpr (std::is_same_v<decltype(m), fixed_dipole<2>>) return m.parameters().switch_start == 0.75;
    return false;
  }));
  CHECK(with_planned_magnet<2>(mutual, o, [](auto m) {
    if constexpr (std::is_same_v<decltype(m), mutual_dipole<2>>)
      return m.parameters().switch_start == 0.75 && m.parameters().predictor_order == 3;
    return false;
  }));
  // the tabulated models cut off sharply: a switch is refused by name, before the table is built
  CHECK_THROWS_WITH_AS(check_model<cutoff_tabulated<2>>(magnetic_choice::tabulated, o),
                       doctest::Contains("switch_start"), invalid_parameter);
  o.switch_start = 1.0;
  o.predictor_order = 5;
  CHECK_THROWS_WITH_AS(check_model<mutual_dipole<2>>(magnetic_choice::mutual, o),
                       doctest::Contains("predictor_order"), invalid_parameter);
}

TEST_CASE(
    "planned magnet: the table cache is built and saved once, read after, rebuilt when it does not fit") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_table_cache.txt";
  fs::remove(path);
  std::ostringstream log;
  const two_sphere_table a = cached_two_sphere_table(path.string(), 5.0, 4.0, &log);
  CHECK(log.str().find("built") != std::string::npos);
  CHECK(fs::exists(path));
  log.str("");
  const two_sphere_table b = cached_two_sphere_table(path.string(), 5.0, 4.0, &log);
  CHECK(log.str().find("read from") != std::string::npos);
  CHECK(b(2.5).f_par == a(2.5).f_par);  // the saved table, exactly
  log.str("");
  (void)cached_two_sphere_table(path.string(), 7.0, 4.0, &log);  // another mu_r: rebuilt, replaced
  CHECK(log.str().find("is for mu_r = 5") != std::string::npos);
  CHECK(two_sphere_table::load(path.string()).mu_r() == 7.0);
  { std::ofstream(path) << "not a table\n"; }
  log.str("");
  (void)cached_two_sphere_table(path.string(), 5.0, 4.0, &log);  // unreadable: reported, rebuilt
  CHECK(log.str().find("rebuilding") != std::string::npos);
  CHECK(two_sphere_table::load(path.string()).mu_r() == 5.0);
  fs::remove(path);
}
