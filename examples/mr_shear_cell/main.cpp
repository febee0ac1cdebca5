// An MR shear cell: chains of iron spheres between two plates in a field across the gap, the top
// plate moving, the fluid resolved (LBM + PSM), the stress on the plate in pascals (seed Sec. 6.2,
// Han, Feng & Owen 2010). The library's main example: scripts/run-example.sh runs it.
//
// Everything comes from the scene file (examples/mr_shear_cell/mr_shear_cell.json, SI units;
// any key can be overridden on the command line as --key value) and the library's planned
// components: the scene planner chooses the lattice, tau, the time step and the contact softening
// (docs/planning.md) and prints every dimensionless group; the start is straight chains of touching
// spheres spanning the gap (spanning_planned_chains) or, with the key start, the particle state of
// a previous run (io/particle_state.hpp: e.g. the chains of a chain_formation run, the seed's
// two-stage study) fitted between the plates (plan/loaded_start.hpp); make_planned_stepper builds the coupled
// stepper (plates, Hertz contacts, the magnetic model, the seed's PSM pair, central differences);
// plate_shear_stress measures the plate's stress (fluid momentum exchange plus the particles'
// contacts) in Pa. The magnetic model is the scene's `model` (fixed, mutual, tabulated,
// tabulated-mutual: plan/planned_magnet.hpp) with the interaction range `cutoff` (radii, default 4),
// for the fixed and mutual models optionally switched off smoothly from `switch_start` r_c, with the
// mutual model's warm start extrapolated (`predictor`, 0-3), and, for the tabulated models, the two-sphere
// table cached in `table_file` (default two_sphere_table_mu2000.txt in the working directory; built and saved
// when absent).
//
// Keys beyond the planner's (mrfluid/plan/scene_file.hpp): chains (straight chains at the start;
// the particle count follows), start (a particle state file instead of chains), strain (total strain),
// average_from (the strain after which the stress is averaged), samples_per_strain (rows of stress.csv per
// unit strain), snapshots (VTK snapshots over the run), steady_block, steady_blocks, steady_tolerance (the
// steady-state test of the stress, observe/plateau.hpp: block means over steady_block strain, steady_blocks
// of them within steady_tolerance), out (output folder).
//
// Output in out/: plan.txt (the plan record), scene.json (the scene as run), stress.csv (time,
// strain, plate stress: fluid, contacts, total [Pa], each the mean over its sample interval),
// summary.csv, particles_*.vtp + particles.pvd and fluid_*.vti + fluid.pvd (ParaView, SI units),
// particles_final.csv (the end state, a start for another run), and shear_cell.png (the chains and
// the stress history) and snapshots.png (the time sequence, seed Fig. 9) when python3 with
// matplotlib is found.
//
//   build/examples/mr_shear_cell --scene examples/mr_shear_cell/mr_shear_cell.json
//   build/examples/mr_shear_cell --scene examples/mr_shear_cell/mr_shear_cell.json --shear_rate 250
//   --field 2.66e4
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "mrfluid/core/parallel.hpp"
#include "mrfluid/io/atomic_file.hpp"
#include "mrfluid/io/particle_state.hpp"
#include "mrfluid/io/plot_script.hpp"
#include "mrfluid/observe/plateau.hpp"
#include "mrfluid/observe/progress.hpp"
#include "mrfluid/observe/wall_stress.hpp"
#include "mrfluid/plan/loaded_start.hpp"
#include "mrfluid/plan/planned_magnet.hpp"
#include "mrfluid/plan/planned_snapshots.hpp"
#include "mrfluid/plan/planned_stepper.hpp"
#include "mrfluid/plan/scene_command_line.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;

namespace {

struct cell_options {
  std::size_t chains = 4;
  double strain = 4.0;
  double average_from = 1.0;
  double samples_per_strain = 50;
  int snapshots = 8;
  plateau_detector<>::params steady{0.5, 4, 0.05};  // blocks of 0.5 strain, 4 within 5 %
  planned_magnet_options magnet;                    // r_c, the two-sphere table's cache file
  std::string start;  // a particle state (io/particle_state.hpp) to start from, instead of chains
  std::string out = "output/mr_shear_cell";
};

std::string stress_text(double sigma) {
  char b[64];
  std::snprintf(b, sizeof b, "mean stress so far %.4g Pa", sigma);
  return b;
}

// Runs the planned cell and writes the outputs of the header comment; returns the mean stress [Pa].
template <class Psm, class Law, class Magnet>
double run_cell(const scene_plan& plan, const cell_options& o, const std::optional<fitted_start>& loaded,
                Magnet magnet) {
  auto s = make_planned_stepper<Psm, Law>(
      plan, loaded ? planned_particles_at<2>(plan, *loaded) : spanning_planned_chains<2>(plan, o.chains),
      std::move(magnet));
  const auto& sc = plan.scene;
  const double gd = sc.shear_rate, eta_gd = sc.viscosity * sc.shear_rate;
  const double sigma_m = magnetic_stress(sc.mu_f, sc.beta(), sc.field);
  const fs::path out(o.out);

  atomic_ofstream csv(out / "stress.csv");  // renamed into place by commit()
  plan.write_record(csv);
  csv << "time_s,strain,sigma_fluid_Pa,sigma_contacts_Pa,sigma_total_Pa\n";
  planned_snapshots snapshots(plan, out);
  auto snapshot = [&]() { snapshots.write(s); };  // with chain labels and the fluid

  const double sample = 1.0 / o.samples_per_strain;
  const double snap_every = o.strain / std::max(1, o.snapshots);
  double next_sample = sample, next_snap = 0;
  plateau_detector<> plateau(o.steady);
  plate_stress acc;  // the sum over the steps of the current sample interval
  std::size_t in_sample = 0, averaged = 0, steps = 0;
  double mean_sum = 0;
  progress_meter progress("strain", o.strain);
  snapshot();
  while (s.time() * gd < o.strain) {
    s.step();
    ++steps;
    const plate_stress p = plate_shear_stress(s);
    acc.fluid += p.fluid;
    acc.contacts += p.contacts;
    ++in_sample;
    const double strain = s.time() * gd;
    plateau.add(strain, p.total());
    if (strain >= o.average_from) {
      mean_sum += p.total();
      ++averaged;
    }
    if (strain >= next_sample) {
      const double k = 1.0 / static_cast<double>(in_sample);
      csv << s.time() << ',' << strain << ',' << k * acc.fluid << ',' << k * acc.contacts << ','
          << k * acc.total() << '\n';
      acc = {};
      in_sample = 0;
      next_sample += sample;
    }
    if (strain >= next_snap) {
      snapshot();
      next_snap += snap_every;
    }
    if (progress.due())
      progress.update(steps, s.time(), strain,
                      averaged ? stress_text(mean_sum / static_cast<double>(averaged)) : std::string());
  }
  snapshot();
  csv.commit();
  {
    atomic_ofstream f(out / "particles_final.csv");  // a start for another run (key start)
    plan.write_record(f);
    write_particle_state(f, s.particles(), s.dem().box());
    f.commit();
  }
  const double wall = progress.elapsed();
  const double sigma = averaged ? mean_sum / static_cast<double>(averaged) : 0.0;
  std::printf("\nsheared to strain %.3g in %zu steps, %.1f s wall (%.0f steps/s)\n", o.strain, steps, wall,
              static_cast<double>(steps) / wall);
  std::printf("plate shear stress, mean over strain %.3g-%.3g: %.4g Pa\n", o.average_from, o.strain, sigma);
  std::printf("  carrier fluid alone eta gamma_dot = %.4g Pa: the chains multiply it %.3g times\n", eta_gd,
              sigma / eta_gd);
  std::printf("  sigma / (mu_f beta^2 H0^2) = %.4g at Mn = %.4g\n", sigma / sigma_m,
              mason_number(sc.viscosity, gd, sc.mu_f, sc.beta(), sc.field));
  if (plateau.holds()) {
    std::printf(
        "  steady (blocks of %.3g strain, %d within %.3g): from strain %.3g, plateau %.4g Pa (block means "
        "within %.2g %%)\n",
        o.steady.block, o.steady.blocks, o.steady.tolerance, plateau.steady_from(), plateau.mean(),
        100 * plateau.spread());
  } else if (plateau.steady()) {  // settled once, then moved on (observe/plateau.hpp, holds)
    std::printf(
        "  NOT steady: a plateau of %.4g Pa from strain %.3g did not hold (a block mean since is %.2g %% "
        "off it, more than twice the tolerance %.3g): shear further\n",
        plateau.mean(), plateau.steady_from(), 100 * plateau.spread(), o.steady.tolerance);
  } else {
    std::printf("  NOT steady by strain %.3g (blocks of %.3g strain, %d within %.3g): shear further\n",
                o.strain, o.steady.block, o.steady.blocks, o.steady.tolerance);
  }
  atomic_ofstream sum(out / "summary.csv");
  plan.write_record(sum);
  sum << "shear_rate_1_s,field_A_m,mason_number,chains,particles,strain,mean_stress_Pa,eta_gamma_dot_Pa,"
         "stress_over_magnetic_stress,steps,wall_s,steady,steady_from_strain,plateau_stress_Pa,plateau_"
         "spread\n";
  sum << gd << ',' << sc.field << ',' << mason_number(sc.viscosity, gd, sc.mu_f, sc.beta(), sc.field) << ','
      << (loaded ? 0 : o.chains) << ',' << sc.particles << ',' << o.strain << ',' << sigma << ',' << eta_gd
      << ',' << sigma / sigma_m << ',' << steps << ',' << wall << ',' << (plateau.holds() ? 1 : 0) << ','
      << plateau.steady_from() << ',' << plateau.mean() << ',' << plateau.spread() << '\n';
  sum.commit();
  return sigma;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    scene_command_line cli("mr_shear_cell",
                           "An MR shear cell: chains between plates in a field across the gap, the top plate "
                           "moving, the fluid resolved; the plate's shear stress in Pa (seed Sec. 6.2).",
                           MRFLUID_DEFAULT_SCENE);
    cli.keys(planner_scene_keys())
        .key("chains", "straight chains of touching spheres at the start", "4")
        .key("start", "a particle state file to start from instead of chains", "particles_final.csv")
        .key("cutoff", "magnetic interaction range r_c / R", "4")
        .key("switch_start",
             "fixed, mutual: switch the interaction off smoothly from this fraction of r_c (1: sharp)", "1")
        .key("predictor", "mutual: warm start extrapolated from the last 1 + this many solutions (0-3)", "0")
        .key("table_file", "the tabulated models' two-sphere table cache", "two_sphere_table_mu2000.txt")
        .key("strain", "total strain", "4")
        .key("average_from", "the stress is averaged from this strain on", "1")
        .key("samples_per_strain", "rows of stress.csv per unit strain", "50")
        .key("snapshots", "VTK snapshots over the run", "8")
        .key("steady_block", "steady-state test: block length [strain]", "0.5")
        .key("steady_blocks", "steady-state test: number of blocks", "4")
        .key("steady_tolerance", "steady-state test: relative spread of the block means", "0.05")
        .key("out", "output folder", "output/mr_shear_cell");
    const auto parsed = cli.parse(argc, argv);
    if (!parsed) return cli.exit_code();
    scene_settings settings = *parsed;
    const scene_settings as_given = settings;
    cell_options o;
    const bool chains_given = settings.contains("chains");
    o.chains = take_number(settings, "chains", o.chains);
    o.start = take_word(settings, "start", o.start);
    o.magnet.cutoff_radii = take_number(settings, "cutoff", o.magnet.cutoff_radii);
    o.magnet.switch_start = take_number(settings, "switch_start", o.magnet.switch_start);
    o.magnet.predictor_order = take_number(settings, "predictor", o.magnet.predictor_order);
    o.magnet.table_file = take_word(settings, "table_file", std::string("two_sphere_table_mu2000.txt"));
    o.strain = take_number(settings, "strain", o.strain);
    o.average_from = take_number(settings, "average_from", o.average_from);
    o.samples_per_strain = take_number(settings, "samples_per_strain", o.samples_per_strain);
    o.snapshots = take_number(settings, "snapshots", o.snapshots);
    o.steady.block = take_number(settings, "steady_block", o.steady.block);
    o.steady.blocks = take_number(settings, "steady_blocks", o.steady.blocks);
    o.steady.tolerance = take_number(settings, "steady_tolerance", o.steady.tolerance);
    o.out = take_word(settings, "out", o.out);
    require(o.strain > 0, "strain", o.strain, "must be positive");
    require(o.average_from >= 0 && o.average_from < o.strain, "average_from", o.average_from,
            "must lie in [0, strain)");
    require(o.samples_per_strain > 0, "samples_per_strain", o.samples_per_strain, "must be positive");
    scene_request r = take_scene_request(settings);
    require_all_used(settings);
    require(r.scene.shear_rate > 0, "shear_rate", r.scene.shear_rate,
            "must be positive in a shear cell [1/s]");
    std::optional<fitted_start> loaded;
    if (!o.start.empty()) {
      require(!chains_given, "chains", o.chains, "cannot be given with start (the state has its particles)");
      loaded = fit_state_to_scene(read_particle_state(o.start), r.scene, r.bounds.overlap);
      r.scene.particles = loaded->size();
    } else {
      r.scene.particles = o.chains * particles_per_spanning_chain(r.scene);
    }
    r.scene.duration = o.strain;
    r.scene.duration_in = duration_unit::strain;
    r.scene.typical_separation = 2 * r.scene.radius;  // touching spheres in the chains
    if (r.choices.hydrodynamics == hydrodynamics_choice::automatic)
      r.choices.hydrodynamics = hydrodynamics_choice::resolved;
    if (r.choices.magnetic == magnetic_choice::automatic) r.choices.magnetic = magnetic_choice::mutual;
    const scene_plan plan = plan_scene(r.scene, r.bounds, r.choices);
    require(plan.resolved(), "hydrodynamics", to_string(plan.hydrodynamics),
            "must be resolved in the shear cell");
    require(plan.scene.dimension == 2, "dimension", plan.scene.dimension, "the example builds a 2D cell");

    if (loaded) {
      std::printf("MR shear cell: %zu spheres (R = %.3g um) from %s across a %.3g um gap, %.3g um long\n",
                  loaded->size(), 1e6 * r.scene.radius, o.start.c_str(), 1e6 * r.scene.gap(),
                  1e6 * r.scene.box[0]);
      std::printf(
          "  plates put at the height where the fewest spheres cross them (shift %.4g um): %zu moved "
          "onto a plate, %zu left out\n",
          1e6 * loaded->shift, loaded->moved, loaded->removed);
    } else {
      std::printf(
          "MR shear cell: %zu chains of %zu spheres (R = %.3g um) across a %.3g um gap, %.3g um long\n",
          o.chains, particles_per_spanning_chain(r.scene), 1e6 * r.scene.radius, 1e6 * r.scene.gap(),
          1e6 * r.scene.box[0]);
    }
    std::printf(
        "  shear rate %.4g 1/s (top plate at %.4g m/s), field %.4g A/m across the gap, eta = %.3g Pa s\n",
        r.scene.shear_rate, r.scene.shear_rate * r.scene.gap(), r.scene.field, r.scene.viscosity);
    plan.print(std::cout);
    std::printf("  threads: %d (OMP_NUM_THREADS; the results do not depend on it)\n",
                mrfluid::thread_count());
    fs::create_directories(o.out);
    {
      std::ofstream f(fs::path(o.out) / "plan.txt");
      plan.write_record(f);
      write_scene_file(fs::path(o.out) / "scene.json", as_given);  // rerun: --scene out/scene.json
    }
    if (plan.scene.frictional())
      std::printf(
          "  contacts with friction mu = %.3g, rolling resistance mu_r = %.3g (the seed's are "
          "frictionless)\n",
          plan.scene.friction, plan.scene.rolling_friction);
    with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
      with_planned_contact_law(plan, [&]<class Law>(std::type_identity<Law>) {
        with_planned_magnet<2>(
            plan, o.magnet, [&](auto magnet) { run_cell<Psm, Law>(plan, o, loaded, std::move(magnet)); },
            &std::cout);
      });
    });
    plot_scripts plots(argv[0]);
    for (const char* script : {"plot_shear_cell.py", "plot_snapshots.py"}) plots.run(script, {o.out});
    std::printf("outputs in %s\n", o.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mr_shear_cell: %s\n", e.what());
    return 2;
  }
}
