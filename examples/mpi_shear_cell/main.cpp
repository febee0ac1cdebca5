// The MR shear cell over MPI ranks: examples/mr_shear_cell's planned scene (chains of iron spheres
// between two plates in a field across the gap, the top plate moving, the fluid resolved by LBM +
// PSM) run by distributed_coupled_stepper, the lattice and the particles split into blocks over the
// ranks (docs/parallel.md). The plate's shear stress in pascals (seed Sec. 6.2, Han, Feng & Owen
// 2010), written by rank 0.
//
// Everything comes from the scene file (examples/mpi_shear_cell/mpi_shear_cell.json, SI units; any
// key can be overridden on the command line as --key value) and the library's planned components:
// the scene planner chooses the lattice, tau, the time step and the contact softening
// (docs/planning.md); the start is straight chains of touching spheres spanning the gap
// (spanning_planned_chains); make_planned_distributed_stepper builds the stepper;
// plate_shear_stress measures the plate's stress. Over ranks the magnetic model is `fixed` or
// `mutual` (solved by CG, distributed_cg), and the magnetism stops at the plates
// (magnetism_across_plates = walls): what the decomposition has so far.
//
// Keys beyond the planner's: chains (straight chains at the start), strain (total strain),
// average_from (the strain after which the stress is averaged), samples_per_strain (rows of
// stress.csv per unit strain), cutoff (magnetic range r_c / R), out (output folder).
// Output in out/ (rank 0): plan.txt, stress.csv (time, strain, plate stress: fluid, contacts,
// total [Pa], each the mean over its sample interval), summary.csv, checkpoint.* (the end state,
// restartable on any rank count).
//
//   mpiexec -n 2 build/examples/mpi_shear_cell --scene examples/mpi_shear_cell/mpi_shear_cell.json
//   (as root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
#include <mpi.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <type_traits>

#include "mrfluid/io/atomic_file.hpp"
#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/mpi/collective.hpp"
#include "mrfluid/mpi/planned_distributed_stepper.hpp"
#include "mrfluid/observe/progress.hpp"
#include "mrfluid/observe/wall_stress.hpp"
#include "mrfluid/plan/planned_magnet.hpp"
#include "mrfluid/plan/scene_command_line.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;

namespace {

struct cell_options {
  std::size_t chains = 2;
  double strain = 1.0;
  double average_from = 0.25;
  double samples_per_strain = 50;
  double cutoff = 4.0;
  std::string out = "output/mpi_shear_cell";
};

// Runs the planned cell on every rank; rank 0 writes the outputs and prints progress.
template <class Psm, class Magnet>
void run_cell(const scene_plan& plan, const cell_options& o, Magnet magnet) {
  const bool root = rank_in(MPI_COMM_WORLD) == 0;
  auto s = make_planned_distributed_stepper<Psm>(
      MPI_COMM_WORLD, plan, spanning_planned_chains<2>(plan, o.chains), std::move(magnet));
  const double gd = plan.scene.shear_rate, eta_gd = plan.scene.viscosity * gd;
  const fs::path out(o.out);
  std::optional<atomic_ofstream> csv;  // rank 0's; renamed into place by commit()
  if (root) {
    csv.emplace(out / "stress.csv");
    plan.write_record(*csv);
    *csv << "time_s,strain,sigma_fluid_Pa,sigma_contacts_Pa,sigma_total_Pa\n";
  }
  const double sample = 1.0 / o.samples_per_strain;
  double next_sample = sample, mean_sum = 0;
  plate_stress acc;
  std::size_t in_sample = 0, averaged = 0, steps = 0;
  progress_meter progress("strain", o.strain);
  while (s->time() * gd < o.strain) {
    s->step();
    ++steps;
    const plate_stress p = plate_shear_stress(*s);  // collective: the walls' forces are gathered
    acc.fluid += p.fluid, acc.contacts += p.contacts;
    ++in_sample;
    const double strain = s->time() * gd;
    if (strain >= o.average_from) mean_sum += p.total(), ++averaged;
    if (strain >= next_sample) {
      const double k = 1.0 / static_cast<double>(in_sample);
      if (root)
        *csv << s->time() << ',' << strain << ',' << k * acc.fluid << ',' << k * acc.contacts << ','
             << k * acc.total() << '\n';
      acc = {}, in_sample = 0, next_sample += sample;
    }
    if (root && progress.due()) {
      char text[64];
      std::snprintf(text, sizeof text, "mean stress so far %.4g Pa",
                    averaged ? mean_sum / static_cast<double>(averaged) : 0.0);
      progress.update(steps, s->time(), strain, averaged ? text : "");
    }
  }
  s->save(out / "checkpoint");  // each rank its blocks and particles, rank 0 the indices
  const double sigma = averaged ? mean_sum / static_cast<double>(averaged) : 0.0;
  if (!root) return;
  csv->commit();
  const double wall = progress.elapsed();
  std::printf("\nsheared to strain %.3g in %zu steps on %d ranks, %.1f s wall (%.0f steps/s)\n", o.strain,
              steps, size_of(MPI_COMM_WORLD), wall, static_cast<double>(steps) / wall);
  std::printf(
      "plate shear stress, mean over strain %.3g-%.3g: %.4g Pa (carrier alone eta gamma_dot = %.4g Pa)\n",
      o.average_from, o.strain, sigma, eta_gd);
  atomic_ofstream sum(out / "summary.csv");
  plan.write_record(sum);
  sum << "shear_rate_1_s,field_A_m,chains,particles,strain,mean_stress_Pa,eta_gamma_dot_Pa,steps,wall_s,"
         "ranks\n";
  sum << gd << ',' << plan.scene.field << ',' << o.chains << ',' << plan.scene.particles << ',' << o.strain
      << ',' << sigma << ',' << eta_gd << ',' << steps << ',' << wall << ',' << size_of(MPI_COMM_WORLD)
      << '\n';
  sum.commit();
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);  // the library's threads call no MPI
  int code = 0;
  try {
    scene_command_line cli(
        "mpi_shear_cell",
        "An MR shear cell over MPI ranks: chains between plates in a field across the gap, "
        "the top plate moving, the fluid resolved; the plate's shear stress in Pa.",
        MRFLUID_DEFAULT_SCENE);
    cli.keys(planner_scene_keys())
        .key("chains", "straight chains of touching spheres at the start", "2")
        .key("cutoff", "magnetic interaction range r_c / R", "4")
        .key("strain", "total strain", "1")
        .key("average_from", "the stress is averaged from this strain on", "0.25")
        .key("samples_per_strain", "rows of stress.csv per unit strain", "50")
        .key("out", "output folder", "output/mpi_shear_cell");
    const auto parsed = cli.parse(argc, argv);
    if (!parsed) {
      MPI_Finalize();
      return cli.exit_code();
    }
    scene_settings settings = *parsed;
    cell_options o;
    o.chains = take_number(settings, "chains", o.chains);
    o.cutoff = take_number(settings, "cutoff", o.cutoff);
    o.strain = take_number(settings, "strain", o.strain);
    o.average_from = take_number(settings, "average_from", o.average_from);
    o.samples_per_strain = take_number(settings, "samples_per_strain", o.samples_per_strain);
    o.out = take_word(settings, "out", o.out);
    require(o.strain > 0, "strain", o.strain, "must be positive");
    require(o.average_from >= 0 && o.average_from < o.strain, "average_from", o.average_from,
            "must lie in [0, strain)");
    require(o.samples_per_strain > 0, "samples_per_strain", o.samples_per_strain, "must be positive");
    scene_request r = take_scene_request(settings);
    require_all_used(settings);
    require(r.scene.shear_rate > 0, "shear_rate", r.scene.shear_rate,
            "must be positive in a shear cell [1/s]");
    r.scene.particles = o.chains * particles_per_spanning_chain(r.scene);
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
    const bool root = rank_in(MPI_COMM_WORLD) == 0;
    if (root) {
      std::printf(
          "MR shear cell over %d ranks: %zu chains of %zu spheres (R = %.3g um) across a %.3g um gap\n",
          size_of(MPI_COMM_WORLD), o.chains, particles_per_spanning_chain(r.scene), 1e6 * r.scene.radius,
          1e6 * r.scene.gap());
      plan.print(std::cout);
      fs::create_directories(o.out);
      std::ofstream f(fs::path(o.out) / "plan.txt");
      plan.write_record(f);
    }
    MPI_Barrier(MPI_COMM_WORLD);  // the output folder exists for every rank's checkpoint part
    const auto mp = planned_magnetism<2>(plan);
    with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
      switch (plan.magnetic) {
        case magnetic_choice::fixed:
          run_cell<Psm>(plan, o, fixed_dipole<2>({mp, o.cutoff, 0.0}));
          break;
        case magnetic_choice::mutual:
          // across ranks a failed solve throws on every rank (distributed_dem: no serial fall-back)
          run_cell<Psm>(
              plan, o,
              mutual_dipole<2, double, conjugate_gradient>({mp, o.cutoff, 0.0, on_failure::throw_error}));
          break;
        default:
          throw_invalid("model", to_string(plan.magnetic), "must be fixed or mutual over MPI ranks");
      }
    });
    if (root) std::printf("outputs in %s\n", o.out.c_str());
  } catch (const std::exception& e) {
    // every rank meets the same input errors; the library's collective errors throw on every rank
    if (rank_in(MPI_COMM_WORLD) == 0) std::fprintf(stderr, "mpi_shear_cell: %s\n", e.what());
    code = 2;
  }
  MPI_Finalize();
  return code;
}
