// Scene files: a physical scene, the planner's bounds and choices as one JSON object of SI values
// (`//` and `/* */` comments allowed), with command-line overrides (plan/scene_command_line.hpp).
// The examples run from them (examples/*/*.json) and write the scene as run and the resolved plan
// beside their outputs, so that a run can be repeated from its output folder.
//
//   scene_settings s = read_scene_file("examples/mr_shear_cell/mr_shear_cell.json");
//   s["shear_rate"] = "250";                             // an override (the command line's job)
//   scene_request r = take_scene_request(s);            // consumes the planner's keys
//   const double strain = take_number(s, "strain", 5.0); // the example's own keys
//   require_all_used(s);                                 // an unknown key is an error, not ignored
//
// The planner's keys, with their meaning and unit, are planner_scene_keys() (--help prints them).
// Values are kept as text (numbers with every digit JSON gave them) until a take_* converts them,
// so a file value and a command-line value go through the same checks.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/io/atomic_file.hpp"
#include "mrfluid/plan/scene_planner.hpp"

namespace mrfluid {

/// The keys and values of a scene file, in order of the keys.
using scene_settings = std::map<std::string, std::string>;

/// One key of a scene: its name, what it is (with its unit) and a valid value (for tests, help).
struct scene_key {
  std::string name, help, example;
};

/// Reads a scene file: one JSON object whose members are numbers, words or booleans. Throws
/// io_error when the file cannot be read and invalid_parameter naming the file (and the line and
/// column, or the key) for text that is not JSON or a value that is not a number, word or boolean.
[[nodiscard]] inline scene_settings read_scene_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw io_error("mrfluid: cannot read scene file '" + path.string() + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, a number out of range, ...
    throw invalid_parameter("scene file",
                            "mrfluid: " + path.string() + ": not a JSON scene (" + e.what() + ")");
  }
  if (!j.is_object())
    throw invalid_parameter("scene file", "mrfluid: " + path.string() + ": a scene is one JSON object {...}");
  scene_settings s;
  for (const auto& [key, value] : j.items()) {
    if (value.is_string())
      s[key] = value.get<std::string>();
    else if (value.is_number() || value.is_boolean())
      s[key] = value.dump();  // integers as written, doubles with every digit (round trip)
    else
      throw invalid_parameter(key, "mrfluid: " + path.string() + ": key '" + key + "' = " + value.dump() +
                                       " is not a number, word or boolean");
  }
  return s;
}

/// The settings as a JSON object (a value that reads fully as a number is written as one), so
/// that read_scene_file gives `s` back.
[[nodiscard]] inline nlohmann::json scene_to_json(const scene_settings& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, text] : s) {
    auto number = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (number.is_number())
      j[key] = std::move(number);  // the number exactly as given
    else
      j[key] = text;
  }
  return j;
}

/// Writes the settings as a scene file (atomically: a failed write keeps the old file).
inline void write_scene_file(const std::filesystem::path& path, const scene_settings& s) {
  atomic_ofstream f(path);
  f << scene_to_json(s).dump(2) << '\n';
  f.commit();
}

/// Removes `key` and parses its value as a number (default when absent); invalid_parameter names
/// the key and the text when it is not one.
template <class T>
[[nodiscard]] T take_number(scene_settings& s, const std::string& key, T fallback) {
  const auto it = s.find(key);
  if (it == s.end()) return fallback;
  std::istringstream is(it->second);
  T v{};
  is >> v;
  const bool negative_count = std::is_unsigned_v<T> && it->second.find('-') != std::string::npos;
  if (!is || !(is >> std::ws).eof() || negative_count)
    throw invalid_parameter(key, "mrfluid: scene key " + key + " = '" + it->second + "' is not a number");
  s.erase(it);
  return v;
}

/// Removes `key` and returns its text (default when absent).
[[nodiscard]] inline std::string take_word(scene_settings& s, const std::string& key,
                                           std::string fallback = {}) {
  const auto it = s.find(key);
  if (it == s.end()) return fallback;
  std::string v = it->second;
  s.erase(it);
  return v;
}

/// Throws invalid_parameter naming the first key that nobody took (a typo must not be ignored).
inline void require_all_used(const scene_settings& s) {
  if (!s.empty())
    throw invalid_parameter(s.begin()->first, "mrfluid: unknown scene key '" + s.begin()->first + "' = '" +
                                                  s.begin()->second + "'");
}

/// The planner's keys (take_scene_request), each with its meaning, unit and a valid value.
[[nodiscard]] inline const std::vector<scene_key>& planner_scene_keys() {
  static const std::vector<scene_key> keys{
      {"dimension", "2 or 3", "2"},
      {"box_x", "box length along x (the flow of a shear cell) [m]", "48e-6"},
      {"box_y", "box length along y (the gap W of a 2D shear cell) [m]", "24e-6"},
      {"box_z", "box length along z (3D) [m]", "0"},
      {"particles", "number of particles", "16"},
      {"radius", "particle radius R [m]", "1.5e-6"},
      {"particle_density", "rho_p [kg/m^3]", "7000"},
      {"youngs_modulus", "particles' E [Pa] (the plan softens it to the planned overlap)", "200e9"},
      {"poisson_ratio", "particles' nu", "0.29"},
      {"friction", "Coulomb mu of particle and plate contacts (0: frictionless, the seed)", "0"},
      {"rolling_friction", "rolling resistance mu_r of the contacts (0: none)", "0"},
      {"viscosity", "carrier's eta [Pa s]", "0.1"},
      {"fluid_density", "carrier's rho_f [kg/m^3]", "1000"},
      {"mu_f", "carrier's permeability [H/m]", "1.2566370614359173e-06"},
      {"permeability_ratio", "mu_r = mu_p / mu_f", "2000"},
      {"field", "H0 [A/m] (across the gap of a shear cell)", "1.33e4"},
      {"shear_rate", "gamma_dot = v0 / W [1/s]; > 0 makes a shear cell", "100"},
      {"duration", "how long to simulate, in duration_in", "1"},
      {"duration_in", "seconds | magnetic_times | strain", "strain"},
      {"lattice_spacing", "h [m]", "0.5e-6"},
      {"closest_gap", "smallest (d - 2R) / R the scene reaches", "1e-3"},
      {"typical_separation", "nearest-neighbour centre distance [m]; 0: from the density", "0"},
      {"model", "magnetic model: automatic | fixed | mutual | tabulated | tabulated-mutual", "mutual"},
      {"hydrodynamics", "automatic | resolved | free_draining", "resolved"},
      {"collision", "automatic | bgk_seed | trt_seed | bgk_superposition | trt_superposition", "bgk_seed"},
      {"acceleration", "time step / the seed's step; 0: the largest the bounds allow", "0"},
      {"magnetism_across_plates", "periodic | walls (a shear cell's magnetism)", "periodic"},
      {"fluid_start", "rest | couette (a shear cell's fluid at the start)", "rest"},
      {"particle_reynolds", "bound on Re_p", "0.05"},
      {"channel_reynolds", "bound on Re_W of a shear cell", "0.5"},
      {"mach", "bound on the lattice Mach number", "0.05"},
      {"stokes", "bound on the Stokes number t_p / t_ref", "0.05"},
      {"overlap", "largest contact overlap / R", "0.01"},
      {"tau_max", "largest relaxation time tau", "5"},
      {"drag_error", "bound on the tabulated PSM drag error", "0.15"},
      {"magnetic_error", "bound on the two-body force error at the closest gap", "0.1"},
      {"free_draining_error", "bound on free draining's hydrodynamic-interaction error", "0.05"},
      {"min_density_ratio", "smallest rho_p / rho_f the plan may simulate", "3"},
  };
  return keys;
}

/// What the planner needs from a scene file.
struct scene_request {
  physical_scene scene;
  plan_bounds bounds;
  plan_choices choices;
};

/// Takes the planner's keys (header comment) out of `s`, over the defaults of physical_scene,
/// plan_bounds and plan_choices.
[[nodiscard]] inline scene_request take_scene_request(scene_settings& s) {
  scene_request r;
  auto num = [&](const char* key, auto& field) { field = take_number(s, key, field); };
  auto& sc = r.scene;
  num("dimension", sc.dimension);
  num("box_x", sc.box[0]);
  num("box_y", sc.box[1]);
  num("box_z", sc.box[2]);
  num("particles", sc.particles);
  num("radius", sc.radius);
  num("particle_density", sc.particle_density);
  num("youngs_modulus", sc.youngs_modulus);
  num("poisson_ratio", sc.poisson_ratio);
  num("friction", sc.friction);
  num("rolling_friction", sc.rolling_friction);
  num("viscosity", sc.viscosity);
  num("fluid_density", sc.fluid_density);
  num("mu_f", sc.mu_f);
  num("permeability_ratio", sc.permeability_ratio);
  num("field", sc.field);
  num("shear_rate", sc.shear_rate);
  num("duration", sc.duration);
  num("lattice_spacing", sc.lattice_spacing);
  num("closest_gap", sc.closest_gap);
  num("typical_separation", sc.typical_separation);
  if (const auto d = take_word(s, "duration_in"); !d.empty()) {
    const std::map<std::string, duration_unit> names{{"seconds", duration_unit::seconds},
                                                     {"magnetic_times", duration_unit::magnetic_times},
                                                     {"strain", duration_unit::strain}};
    if (!names.count(d))
      throw invalid_parameter("duration_in",
                              "mrfluid: duration_in = '" + d + "' (seconds, magnetic_times or strain)");
    sc.duration_in = names.at(d);
  }
  auto& b = r.bounds;
  num("particle_reynolds", b.particle_reynolds);
  num("channel_reynolds", b.channel_reynolds);
  num("mach", b.mach);
  num("stokes", b.stokes);
  num("overlap", b.overlap);
  num("tau_max", b.tau_max);
  num("drag_error", b.drag_error);
  num("magnetic_error", b.magnetic_error);
  num("free_draining_error", b.free_draining_error);
  num("min_density_ratio", b.min_density_ratio);
  num("acceleration", r.choices.acceleration);
  if (const auto m = take_word(s, "magnetism_across_plates"); !m.empty()) {
    if (m != "periodic" && m != "walls")
      throw invalid_parameter("magnetism_across_plates",
                              "mrfluid: magnetism_across_plates = '" + m + "' (periodic or walls)");
    r.choices.magnetism_across_plates = m == "periodic";
  }
  if (const auto f = take_word(s, "fluid_start"); !f.empty()) {
    if (f != "rest" && f != "couette")
      throw invalid_parameter("fluid_start", "mrfluid: fluid_start = '" + f + "' (rest or couette)");
    r.choices.start_fluid = f == "couette" ? fluid_start::couette : fluid_start::rest;
  }
  if (const auto m = take_word(s, "model"); !m.empty()) {
    const std::map<std::string, magnetic_choice> names{
        {"automatic", magnetic_choice::automatic},
        {"fixed", magnetic_choice::fixed},
        {"mutual", magnetic_choice::mutual},
        {"tabulated", magnetic_choice::tabulated},
        {"tabulated-mutual", magnetic_choice::tabulated_mutual}};
    if (!names.count(m))
      throw invalid_parameter("model", "mrfluid: model = '" + m + "' is not a magnetic model");
    r.choices.magnetic = names.at(m);
  }
  if (const auto h = take_word(s, "hydrodynamics"); !h.empty()) {
    const std::map<std::string, hydrodynamics_choice> names{
        {"automatic", hydrodynamics_choice::automatic},
        {"resolved", hydrodynamics_choice::resolved},
        {"free_draining", hydrodynamics_choice::free_draining}};
    if (!names.count(h))
      throw invalid_parameter("hydrodynamics", "mrfluid: hydrodynamics = '" + h +
                                                   "' (automatic, resolved or "
                                                   "free_draining)");
    r.choices.hydrodynamics = names.at(h);
  }
  if (const auto c = take_word(s, "collision"); !c.empty() && c != "automatic") {
    const std::map<std::string, psm_variant> names{{"bgk_seed", psm_variant::bgk_seed},
                                                   {"trt_seed", psm_variant::trt_seed},
                                                   {"bgk_superposition", psm_variant::bgk_superposition},
                                                   {"trt_superposition", psm_variant::trt_superposition}};
    if (!names.count(c)) throw invalid_parameter("collision", "mrfluid: collision = '" + c + "'");
    r.choices.collision = names.at(c);
  }
  return r;
}

}  // namespace mrfluid
