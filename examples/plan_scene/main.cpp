// Plan a physical MR-fluid scene and, optionally, measure what the plan costs (docs/planning.md).
//
// Reads a scene file (JSON, SI units; examples/plan_scene/*.json), lets command-line
// options override any key (--key value; --help lists them), prints the plan (each dimensionless group:
// physical, simulated, bound; the choices and why; steps; predicted wall time), and with --measure N builds
// the planned resolved scene from the library's planned components (random start, plates for a
// shear cell, the planned PSM variant, Hertz with the softened modulus, mutual or fixed dipoles,
// central differences), runs N steps after a short warm-up, and reports the measured cost per
// step and the wall time of the whole plan extrapolated from it. Writes the plan record to
// --out DIR/plan.txt and the scene as run to DIR/scene.json.
//
//   plan_scene --scene examples/plan_scene/seed_shear.json --shear_rate 100 --measure 200
//   plan_scene --scene examples/plan_scene/seed_chains.json --model mutual
//
// Keys: the planner's (mrfluid/plan/scene_file.hpp), and seed (random start), measure (steps), out.
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/plan/planned_stepper.hpp"
#include "mrfluid/plan/scene_command_line.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;

namespace {

struct request {
  scene_request planned;
  std::uint64_t seed = 1;
  std::size_t measure = 0;
  std::string out = "plan_scene_out";
};

request parse(scene_settings s) {
  request r;
  r.planned = take_scene_request(s);
  r.seed = take_number(s, "seed", r.seed);
  r.measure = take_number(s, "measure", r.measure);
  r.out = take_word(s, "out", r.out);
  require_all_used(s);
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
    scene_command_line cli("plan_scene",
                           "Plans a physical MR-fluid scene (every dimensionless group, the choices and why, "
                           "steps, predicted wall time) and with --measure N times N steps of it.",
                           MRFLUID_DEFAULT_SCENE);
    cli.keys(planner_scene_keys())
        .key("seed", "random start of --measure", "1")
        .key("measure", "steps to time (0: plan only)", "200")
        .key("out", "output folder (plan.txt, scene.json)", "plan_scene_out");
    const auto s = cli.parse(argc, argv);
    if (!s) return cli.exit_code();
    const request r = parse(*s);
    const scene_plan plan = plan_scene(r.planned.scene, r.planned.bounds, r.planned.choices);
    plan.print(std::cout);
    fs::create_directories(r.out);
    {
      std::ofstream f(fs::path(r.out) / "plan.txt");
      plan.write_record(f);
    }
    write_scene_file(fs::path(r.out) / "scene.json", *s);  // rerun: --scene out/scene.json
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
