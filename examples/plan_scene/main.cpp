// Plan a physical MR-fluid scene and, optionally, measure what the plan costs (docs/planning.md).
//
// Reads a scene file (key = value lines, SI units; examples/plan_scene/*.scene), lets command-line
// options override any key (--key value), prints the plan (each dimensionless group: physical,
// simulated, bound; the choices and why; steps; predicted wall time), and with --measure N builds
// the planned resolved scene from the library's planned components (random start, plates for a
// shear cell, the planned PSM variant, Hertz with the softened modulus, mutual or fixed dipoles,
// central differences), runs N steps after a short warm-up, and reports the measured cost per
// step and the wall time of the whole plan extrapolated from it. Writes the plan record to
// --out DIR/plan.txt.
//
//   plan_scene --scene examples/plan_scene/seed_shear.scene --shear_rate 100 --measure 200
//   plan_scene --scene examples/plan_scene/seed_chains.scene --model mutual
//
// Keys: dimension, box_x, box_y, box_z, particles, radius, particle_density, youngs_modulus,
// poisson_ratio, viscosity, fluid_density, mu_f, permeability_ratio, field, shear_rate, duration,
// duration_in (seconds | magnetic_times | strain), lattice_spacing, closest_gap,
// typical_separation; model (automatic | fixed | mutual | tabulated), hydrodynamics (automatic |
// resolved | free_draining), collision (automatic | bgk_seed | trt_seed | bgk_superposition |
// trt_superposition), acceleration; the bounds particle_reynolds, channel_reynolds, mach, stokes,
// overlap, tau_max, drag_error, magnetic_error, free_draining_error, min_density_ratio; seed,
// measure, out.
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/plan/planned_stepper.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;

namespace {

using settings = std::map<std::string, std::string>;

// key = value lines; '#' starts a comment
settings read_scene_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read scene file " + path.string());
  settings s;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = line.substr(0, line.find('#'));
    const auto eq = line.find('=');
    auto trim = [](std::string t) {
      const auto a = t.find_first_not_of(" \t\r"), b = t.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
    };
    if (trim(line).empty()) continue;
    if (eq == std::string::npos)
      throw std::runtime_error(path.string() + ":" + std::to_string(n) + ": expected key = value");
    s[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  return s;
}

struct request {
  physical_scene scene;
  plan_bounds bounds;
  plan_choices choices;
  std::uint64_t seed = 1;
  std::size_t measure = 0;
  std::string out = "plan_scene_out";
};

request parse(settings s) {
  request r;
  auto take = [&](const std::string& key, auto& field) {
    const auto it = s.find(key);
    if (it == s.end()) return;
    std::istringstream is(it->second);
    is >> field;
    if (!is || !is.eof())
      throw invalid_parameter(key, "mrfluid: scene key " + key + " = '" + it->second + "' is not a number");
    s.erase(it);
  };
  auto word = [&](const std::string& key) -> std::string {
    const auto it = s.find(key);
    if (it == s.end()) return "";
    std::string v = it->second;
    s.erase(it);
    return v;
  };
  auto& sc = r.scene;
  take("dimension", sc.dimension);
  take("box_x", sc.box[0]);
  take("box_y", sc.box[1]);
  take("box_z", sc.box[2]);
  take("particles", sc.particles);
  take("radius", sc.radius);
  take("particle_density", sc.particle_density);
  take("youngs_modulus", sc.youngs_modulus);
  take("poisson_ratio", sc.poisson_ratio);
  take("viscosity", sc.viscosity);
  take("fluid_density", sc.fluid_density);
  take("mu_f", sc.mu_f);
  take("permeability_ratio", sc.permeability_ratio);
  take("field", sc.field);
  take("shear_rate", sc.shear_rate);
  take("duration", sc.duration);
  take("lattice_spacing", sc.lattice_spacing);
  take("closest_gap", sc.closest_gap);
  take("typical_separation", sc.typical_separation);
  if (const auto d = word("duration_in"); !d.empty()) {
    sc.duration_in =
        d == "strain"           ? duration_unit::strain
        : d == "magnetic_times" ? duration_unit::magnetic_times
        : d == "seconds"
            ? duration_unit::seconds
            : throw invalid_parameter(
                  "duration_in", "mrfluid: duration_in = '" + d + "' (seconds, magnetic_times or strain)");
  }
  auto& b = r.bounds;
  take("particle_reynolds", b.particle_reynolds);
  take("channel_reynolds", b.channel_reynolds);
  take("mach", b.mach);
  take("stokes", b.stokes);
  take("overlap", b.overlap);
  take("tau_max", b.tau_max);
  take("drag_error", b.drag_error);
  take("magnetic_error", b.magnetic_error);
  take("free_draining_error", b.free_draining_error);
  take("min_density_ratio", b.min_density_ratio);
  take("acceleration", r.choices.acceleration);
  take("seed", r.seed);
  take("measure", r.measure);
  if (const auto m = word("model"); !m.empty()) {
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
  if (const auto h = word("hydrodynamics"); !h.empty()) {
    r.choices.hydrodynamics =
        h == "resolved"        ? hydrodynamics_choice::resolved
        : h == "free_draining" ? hydrodynamics_choice::free_draining
        : h == "automatic"     ? hydrodynamics_choice::automatic
                           : throw invalid_parameter("hydrodynamics", "mrfluid: hydrodynamics = '" + h + "'");
  }
  if (const auto c = word("collision"); !c.empty() && c != "automatic") {
    const std::map<std::string, psm_variant> names{{"bgk_seed", psm_variant::bgk_seed},
                                                   {"trt_seed", psm_variant::trt_seed},
                                                   {"bgk_superposition", psm_variant::bgk_superposition},
                                                   {"trt_superposition", psm_variant::trt_superposition}};
    if (!names.count(c)) throw invalid_parameter("collision", "mrfluid: collision = '" + c + "'");
    r.choices.collision = names.at(c);
  }
  if (const auto o = word("out"); !o.empty()) r.out = o;
  if (!s.empty())
    throw invalid_parameter(s.begin()->first, "mrfluid: unknown scene key '" + s.begin()->first + "'");
  return r;
}

// Builds the planned resolved 2D scene and times `steps` steps after a warm-up; ms per step.
template <class Magnet>
double measure_steps(const scene_plan& plan, Magnet magnet, std::uint64_t seed, std::size_t steps) {
  return with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
    auto s = make_planned_stepper<Psm>(plan, random_planned_particles<2>(plan, seed), std::move(magnet));
    for (int k = 0; k < 5; ++k) s.step();  // neighbour lists and coverage at capacity
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < steps; ++k) {
      s.step();
      if ((k + 1) % std::max<std::size_t>(1, steps / 5) == 0)
        std::printf("  measured %zu / %zu steps, t = %.4g s\n", k + 1, steps, s.time());
    }
    return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(steps);
  });
}

}  // namespace

int main(int argc, char** argv) {
  try {
    settings s;
    for (int a = 1; a < argc; ++a) {
      const std::string k = argv[a];
      if (k == "--help" || k == "-h") {
        std::printf(
            "usage: plan_scene [--scene FILE] [--KEY VALUE ...]  (keys: see the header of main.cpp)\n");
        return 0;
      }
      if (k.rfind("--", 0) != 0 || a + 1 >= argc) throw std::runtime_error("expected --key value, got " + k);
      if (k == "--scene") {
        for (const auto& [key, v] : read_scene_file(argv[++a])) s[key] = v;
      } else {
        s[k.substr(2)] = argv[++a];
      }
    }
    const request r = parse(s);
    const scene_plan plan = plan_scene(r.scene, r.bounds, r.choices);
    plan.print(std::cout);
    fs::create_directories(r.out);
    {
      std::ofstream f(fs::path(r.out) / "plan.txt");
      plan.write_record(f);
    }
    if (r.measure > 0) {
      if (!plan.resolved() || plan.scene.dimension != 2)
        throw std::runtime_error("--measure builds the resolved 2D scene; this plan is not one");
      const auto mp = planned_magnetism<2>(plan);
      double ms = 0;
      if (plan.magnetic == magnetic_choice::fixed) {
        ms = measure_steps(plan, fixed_dipole<2>({mp, 4.0, 0.0}), r.seed, r.measure);
      } else if (plan.magnetic == magnetic_choice::mutual) {
        ms = measure_steps(plan,
                           mutual_dipole<2>({mp, 4.0, 0.0, on_failure::fall_back}, gauss_seidel{{1e-5, 200}}),
                           r.seed, r.measure);
      } else {
        throw std::runtime_error(
            "--measure runs fixed or mutual dipoles (the tabulated model needs its table)");
      }
      std::printf(
          "measured %.4g ms per step (predicted %.4g): the whole plan takes %.4g s on this core "
          "(predicted %.4g s)\n",
          ms, 1e3 * plan.predicted_wall_seconds / double(plan.steps), 1e-3 * ms * double(plan.steps),
          plan.predicted_wall_seconds);
      std::ofstream f(fs::path(r.out) / "plan.txt", std::ios::app);
      f << "# plan.measured_ms_per_step = " << ms << '\n';
    }
    std::printf("plan written to %s\n", (fs::path(r.out) / "plan.txt").string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_scene: %s\n", e.what());
    return 2;
  }
}
