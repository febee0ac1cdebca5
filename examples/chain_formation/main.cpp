// Chain formation in a 2D MR-fluid monolayer without a fluid lattice (seed Sec. 6.1).
//
// Scene (seed Sec. 6): periodic 0.237 x 0.1 mm, R = 1.5 um, rho_p = 7000 kg/m^3, eta = 0.1 Pa s,
// mu_f = 4 pi 1e-7, mu_p = 2000 mu_f, H0 = 1.33e4 A/m upwards; 170/341/682/1024 particles for
// 5/10/20/30 % area fraction; random non-overlapping start from a seed; mutual dipole model
// (Gauss-Seidel), Hertz contact with iron's nu and a softened modulus, free-draining Stokes drag
// with the overdamped integrator (the inertial relaxation time m / 6 pi eta R is 35 ns).
// Spheres with in-plane moments (3D dipole field evaluated in the plane). The scene runs on the
// library's coupled_stepper without a fluid lattice (coupling/coupled_stepper.hpp): contacts, then
// the magnetic model with its neighbour list (magnetic/magnetic_interaction.hpp), then the
// overdamped integrator, which carries the Stokes drag.
//
// Every setting is a key of the scene file examples/chain_formation/chain_formation.json (SI units;
// its values are the defaults) and can be overridden on the command line (--key value, or
// --key-with-hyphens; --help lists them all). The scene as run is written to out/scene.json.
//
// Magnetic model (--model): mutual (default; mutual_dipole, Gauss-Seidel), fixed (fixed_dipole),
// tabulated (cutoff_tabulated, fixed moments + exact two-sphere near field) or tabulated-mutual
// (cutoff_tabulated<..., mutual_moments<>>). The two-sphere table of the tabulated models is read
// from --table_file (default two_sphere_table_mu2000.txt in the working directory) and built and
// saved there when missing or unusable, so that a rerun does not rebuild it.
//
// Contact softening and the step come from the scene planner (plan/scene_planner.hpp, free-draining:
// bounds.overlap = --overlap, load factor = --force_factor); every CSV starts with the plan's
// record ('#' lines) and plan.txt holds it. Contact softening: E is chosen so that a contact pressed by F_max
// = force_factor x (the chosen model's attraction of two touching spheres along the field: fixed, mutual, or
// the tabulated value at the table's smallest gap, ~85x the mutual one at mu_r = 2000) overlaps by
// overlap_fraction x R; the largest overlap during the run is measured and reported. The default
// force_factor is 6 for the point-dipole models (along a mutual chain the net pull on a sphere
// reaches 2.5x the pair value) and 1.5 for the tabulated ones (there the touching pair force is the
// largest force: measured 1.0x); the time step scales as 1 / F_max, so a tabulated run takes
// 85 / 6 x 1.5 = 21x the steps of a mutual one per simulated second.
// Time step: 0.075 x 2 gamma / k, k = dF/d(delta) of that contact. Explicit Euler is stable for
// dt < 2 gamma / lambda_max, lambda_max the largest eigenvalue of the contact stiffness matrix: 4 k
// along a chain, up to ~9 k in a close-packed 2D cluster; with a larger step the velocities of
// chains flip-flop (a bounded limit cycle of the nonlinear Hertz springs) and the kinetic energy
// never settles.
//
// Output in --out DIR: kinetic_energy.csv (t, KE, iterations, residual, max overlap / R, largest
// magnetic force on a particle, contacts; every 20th step),
// particles_*.vtp (ParaView), particles_final.csv (x, y, R, chain), summary.csv, scene.json, and
// chains.png, kinetic_energy.png and snapshots.png (the time sequence, particles by speed over the
// fluid speed) when python3 with matplotlib is found (scripts/plot_chains.py, plot_snapshots.py,
// found beside the program: io/plot_script.hpp). Progress lines with the ETA and the KE.
//
// --hydrodynamics resolved runs the same start on the planned PSM lattice (474 x 200 nodes at the
// seed's h, the seed's PSM pair, central differences; docs/planning.md) and adds fluid_*.vti
// (fluid velocity in m/s) and fluid.pvd; particles.pvd holds the particle series in either mode.
// Kinetic energies are the real system's (the planner's mass scaling removed).
//
//   chain_formation --fraction 10 --seed 1 --out out/chains_10
//   chain_formation --fraction 10 --hydrodynamics resolved --out out/chains_10_psm
//   chain_formation --fraction 10 --model tabulated-mutual --out out/chains_10_tabm
//   chain_formation --table out/chains_5 out/chains_10 ...   (the table vs the seed's times)
//   chain_formation --fraction 10 --field 6.65e3 --viscosity 0.05 ...   (another H0 and eta: the
//       time options scale with t_m, so the run is the same dimensionless run; summary.csv
//       records t_m so the response time can be compared in units of t_m)
// scripts/chain_study.py runs the whole study (fractions x starts x hydrodynamics, two at a time,
// resumable) and writes its tables and charts (docs/chain_formation.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/dem/contact/hertz.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/io/atomic_file.hpp"
#include "mrfluid/io/particle_state.hpp"
#include "mrfluid/io/plot_script.hpp"
#include "mrfluid/io/vtk.hpp"
#include "mrfluid/magnetic/cutoff_tabulated.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/magnetic_interaction.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/observe/chains.hpp"
#include "mrfluid/observe/progress.hpp"
#include "mrfluid/observe/steady_state.hpp"
#include "mrfluid/plan/planned_magnet.hpp"
#include "mrfluid/plan/planned_snapshots.hpp"
#include "mrfluid/plan/planned_stepper.hpp"
#include "mrfluid/plan/scene_command_line.hpp"

namespace fs = std::filesystem;
using namespace mrfluid;
using V2 = Eigen::Vector2d;
constexpr double pi = std::numbers::pi;

struct options {
  int fraction = 10;
  unsigned seed = 1;
  std::string out = "chain_formation_out";
  double max_time = 1.0;           // [s] hard stop
  double overlap_fraction = 0.02;  // target largest overlap / R
  double force_factor = 0;         // F_max / (the model's touching-pair attraction); 0: 6 or 1.5
  double threshold = 0.01;         // steady: KE <= threshold * KE_max ...
  double window = 5e-3;            // ... for at least this long [s] and 25 % of t_s
  double snapshot_every = 0.01;    // [s]
  double cutoff_radii = 4.0;       // magnetic cutoff r_c / R (seed Eq. 2.21: 4)
  std::string model = "mutual";    // mutual | fixed | tabulated | tabulated-mutual
  std::string table_file = "two_sphere_table_mu2000.txt";  // the tabulated models' cache
  bool resolved = false;   // --hydrodynamics resolved: the PSM fluid on the planned lattice
  double field = 1.33e4;   // H0 [A/m] (the seed's)
  double viscosity = 0.1;  // eta [Pa s] (the seed's)
  // the seed's scene (Sec. 6), SI
  double box_x = 0.237e-3, box_y = 0.1e-3;  // [m], periodic
  std::size_t particles = 0;                // 0: the seed's count for the fraction
  double radius = 1.5e-6;                   // R [m]
  double particle_density = 7000;           // iron [kg/m^3]
  double permeability_ratio = 2000;         // mu_p / mu_f
  double youngs_modulus = 200e9;            // iron [Pa] (softened by the planner)
  double poisson_ratio = 0.29;              // iron
};

using tabulated_fixed = cutoff_tabulated<2>;
using tabulated_mutual = cutoff_tabulated<2, double, mutual_moments<>>;
using any_model = std::variant<mutual_dipole<2>, fixed_dipole<2>, tabulated_fixed, tabulated_mutual>;

const std::map<int, std::pair<int, double>> seed_scene = {
    {5, {170, 103e-3}}, {10, {341, 73e-3}}, {20, {682, 36e-3}}, {30, {1024, 27e-3}}};

int print_table(const std::vector<std::string>& dirs) {
  std::printf(
      "| area fraction | particles | response time (here) | seed | ratio | chains | mean length | "
      "mean angle to field | max overlap / R | t90 contacts | wall time "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& d : dirs) {
    std::ifstream in(fs::path(d) / "summary.csv");
    std::string header, line;
    while (std::getline(in, header) && header.rfind('#', 0) == 0) {
    }  // the plan record
    if (header.empty() || !std::getline(in, line)) {
      std::fprintf(stderr, "no summary in %s\n", d.c_str());
      continue;
    }
    std::stringstream ss(line);
    std::vector<double> v;
    for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
    // fraction,particles,response_time,seed_time,chains,mean_length,mean_angle,weighted_angle,longest,spanning,max_overlap,wall_s,steady
    std::printf(
        "| %.0f %% | %.0f | %.1f ms%s | %.0f ms | %.2f | %.0f | %.1f | %.1f deg | %.4f | %.1f ms | %.0f s "
        "|\n",
        v[0], v[1], 1e3 * v[2], v[12] > 0 ? "" : " (not steady)", 1e3 * v[3], v[2] / v[3], v[4], v[5], v[6],
        v[10], 1e3 * v[21], v[11]);
  }
  return 0;
}

// Runs the stepper to steady state (or o.max_time) and writes the outputs of the header comment.
template <class Stepper>
int run_scene(Stepper& sys, const options& o, const scene_plan& plan, const periodic_box<2>& box,
              const magnetic_properties<2>& mp, int n, double seed_time, double dt, double E, double f_max,
              double R) {
  // ---- run -----------------------------------------------------------------------------------
  steady_state_detector<> detect({o.threshold, o.window, 0.25});
  atomic_ofstream ke(fs::path(o.out) / "kinetic_energy.csv");  // renamed into place by commit()
  plan.write_record(ke);
  ke << "time_s,kinetic_energy_J,gs_iterations,residual,max_overlap_over_R,max_magnetic_force_N,contacts\n";
  std::vector<std::pair<double, std::size_t>> contact_history;
  double max_overlap = 0, max_fmag = 0, step_fmag = 0;
  int iters_max = 0;
  std::size_t fall_backs = 0;
  particle_set<2> scratch;  // the magnetic forces alone, at the sampled steps
  auto magnetic_force_max = [&]() {
    scratch = sys.particles();
    scratch.clear_forces();
    sys.magnetic().accumulate_forces(scratch, sys.dem().box(), sys.magnetism().pairs().pairs());
    double f = 0;
    for (const auto& v : scratch.force) f = std::max(f, v.norm());
    return f;
  };
  const std::size_t sample = 20;
  double next_snapshot = 0;
  bool steady = false;
  std::size_t steps = 0;
  planned_snapshots vtk_series(plan, o.out);
  // particles with their chain labels, and the fluid velocity [m/s] behind them when resolved
  auto snapshot = [&]() { vtk_series.write(sys); };
  progress_meter progress("", o.max_time);  // the limit; a steady run stops earlier
  const auto& dem = sys.dem();
  while (dem.time() < o.max_time) {
    sys.step();
    ++steps;
    if (progress.due()) {
      char ke_text[48];
      std::snprintf(ke_text, sizeof ke_text, "KE %.3e J", plan.kinetic_energy_to_real(dem.kinetic_energy()));
      progress.update(steps, dem.time(), dem.time(), ke_text);
    }
    const magnetic_report& rep = sys.last_magnetic_report();
    fall_backs += rep.fell_back ? 1 : 0;
    iters_max = std::max(iters_max, rep.iterations);
    max_overlap = std::max(max_overlap, dem.contact_stats().max_overlap_ratio);
    if (steps % sample == 0) {
      step_fmag = magnetic_force_max();
      max_fmag = std::max(max_fmag, step_fmag);
      const double e = plan.kinetic_energy_to_real(dem.kinetic_energy());  // mass-scaled runs: real J
      ke << dem.time() << ',' << e << ',' << rep.iterations << ',' << rep.residual << ','
         << dem.contact_stats().max_overlap_ratio << ',' << step_fmag << ',' << dem.contacts() << '\n';
      contact_history.emplace_back(dem.time(), dem.contacts());
      if (detect.add(dem.time(), e)) {
        steady = true;
        break;
      }
    }
    if (dem.time() >= next_snapshot) {
      snapshot();
      next_snapshot += o.snapshot_every;
    }
  }
  snapshot();
  ke.commit();  // complete on disk, under its name, before the plot script reads it
  const double wall = progress.elapsed();

  // ---- chains --------------------------------------------------------------------------------
  const auto& q = sys.particles();
  cell_list<2> cl(box, 2 * R * 1.05);
  const auto pairs = cl.find_pairs(q.position);
  const auto cs = find_chains(q, box, std::span<const index_pair>(pairs), mp.H0, 0.05);
  {
    atomic_ofstream f(fs::path(o.out) / "particles_final.csv");
    plan.write_record(f);
    write_particle_state(f, q, box, std::span<const int>(cs.label));  // a start for the shear cell
    f.commit();
  }
  const double tr = steady ? detect.response_time() : dem.time();
  // secondary measure: the time at which the number of contacts first reaches 90 % of its final value
  double t90 = 0;
  const std::size_t final_contacts = contact_history.empty() ? 0 : contact_history.back().second;
  for (const auto& [t, c] : contact_history) {
    if (10 * c >= 9 * final_contacts) {
      t90 = t;
      break;
    }
  }
  {
    atomic_ofstream f(fs::path(o.out) / "summary.csv");
    plan.write_record(f);
    f << "fraction,particles,response_time_s,seed_response_time_s,chains,mean_length,mean_angle_deg,"
         "weighted_angle_deg,longest,spanning,max_overlap_over_R,wall_s,steady,steps,dt_s,E_Pa,mean_"
         "iterations,"
         "max_iterations,fall_backs,max_magnetic_force_N,F_max_N,t90_contacts_s,isolated,resolved,"
         "random_seed,cutoff_over_R,field_A_per_m,viscosity_Pa_s,magnetic_time_s\n";
    f << o.fraction << ',' << n << ',' << tr << ',' << seed_time << ',' << cs.chains << ',' << cs.mean_length
      << ',' << cs.mean_orientation_deg << ',' << cs.weighted_orientation_deg << ',' << cs.longest << ','
      << cs.spanning << ',' << max_overlap << ',' << wall << ',' << (steady ? 1 : 0) << ',' << steps << ','
      << dt << ',' << E << ',' << static_cast<double>(sys.magnetic_iterations()) / static_cast<double>(steps)
      << ',' << iters_max << ',' << fall_backs << ',' << max_fmag << ',' << f_max << ',' << t90 << ','
      << cs.isolated << ',' << (o.resolved ? 1 : 0) << ',' << o.seed << ',' << o.cutoff_radii << ','
      << plan.scene.field << ',' << plan.scene.viscosity << ',' << plan.scene.magnetic_time() << '\n';
    f.commit();
  }
  std::printf("  %s after %zu steps, t = %.4f s (wall %.1f s)\n", steady ? "steady" : "NOT steady (max time)",
              steps, dem.time(), wall);
  std::printf(
      "  response time %.1f ms (seed %.0f ms); criterion: KE <= %.3g KE_max from t_s on, held >= %.3g s and "
      ">= 25 %% of t_s\n",
      1e3 * tr, 1e3 * seed_time, o.threshold, o.window);
  std::printf("  contacts reach 90 %% of their final number (%zu) at %.1f ms\n", final_contacts, 1e3 * t90);
  std::printf(
      "  chains %zu (isolated %zu), mean length %.2f, longest %zu, spanning %zu, mean angle to field %.1f "
      "deg "
      "(length-weighted %.1f)\n",
      cs.chains, cs.isolated, cs.mean_length, cs.longest, cs.spanning, cs.mean_orientation_deg,
      cs.weighted_orientation_deg);
  std::printf("  Gauss-Seidel: %.2f iterations per step on average, max %d, fall-backs %zu\n",
              static_cast<double>(sys.magnetic_iterations()) / static_cast<double>(steps), iters_max,
              fall_backs);
  std::printf("  largest overlap %.4f R (target %.3g R); largest net magnetic force %.3e N (F_max %.3e N)\n",
              max_overlap, o.overlap_fraction, max_fmag, f_max);

  plot_scripts plots;  // chains.png, kinetic_energy.png; the time sequence (seed Figs. 4-7): snapshots.png
  plots.run("plot_chains.py", {o.out});
  plots.run("plot_snapshots.py", {o.out});
  return 0;
}

// The scene keys (examples/chain_formation/chain_formation.json) and the command line.
void add_keys(scene_command_line& cli) {
  cli.key("fraction", "area fraction [%]: 5, 10, 20 or 30 (the seed's particle counts)", "10")
      .key("particles", "number of particles; 0: the seed's count for the fraction", "0")
      .key("seed", "random start", "1")
      .key("hydrodynamics", "free | resolved (PSM on the planned lattice)", "free")
      .key("model", "magnetic model: mutual | fixed | tabulated | tabulated-mutual", "mutual")
      .key("table_file", "the tabulated models' two-sphere table cache", "two_sphere_table_mu2000.txt")
      .key("cutoff", "magnetic interaction range r_c / R (the seed's: 4)", "4")
      .key("field", "H0 [A/m] (the time keys scale with t_m)", "1.33e4")
      .key("viscosity", "eta [Pa s] (the time keys scale with t_m)", "0.1")
      .key("box_x", "box length along x, periodic [m]", "0.237e-3")
      .key("box_y", "box length along y (the field), periodic [m]", "0.1e-3")
      .key("radius", "particle radius R [m]", "1.5e-6")
      .key("particle_density", "rho_p [kg/m^3]", "7000")
      .key("permeability_ratio", "mu_r = mu_p / mu_f", "2000")
      .key("youngs_modulus", "particles' E [Pa] (the planner softens it)", "200e9")
      .key("poisson_ratio", "particles' nu", "0.29")
      .key("max_time", "hard stop [s] at the seed's H0 and eta", "1")
      .key("overlap", "target largest overlap / R", "0.02")
      .key("force_factor", "F_max / touching-pair attraction; 0: 6 (point dipoles) or 1.5 (tabulated)", "0")
      .key("threshold", "steady: KE <= threshold x KE_max ...", "0.01")
      .key("window", "... held this long [s] and 25 % of t_s", "5e-3")
      .key("snapshot_every", "VTK snapshot interval [s]", "0.01")
      .key("out", "output folder", "chain_formation_out");
}

// The options from the settings; an unknown key or a bad value is refused by name.
options take_options(scene_settings s) {
  options o;
  o.fraction = take_number(s, "fraction", o.fraction);
  o.particles = take_number(s, "particles", o.particles);
  o.seed = take_number(s, "seed", o.seed);
  const std::string h = take_word(s, "hydrodynamics", "free");
  if (h != "resolved" && h != "free")
    throw invalid_parameter("hydrodynamics", "mrfluid: hydrodynamics = '" + h + "' (free or resolved)");
  o.resolved = h == "resolved";
  o.model = take_word(s, "model", o.model);
  o.table_file = take_word(s, "table_file", o.table_file);
  o.cutoff_radii = take_number(s, "cutoff", o.cutoff_radii);
  o.field = take_number(s, "field", o.field);
  o.viscosity = take_number(s, "viscosity", o.viscosity);
  o.box_x = take_number(s, "box_x", o.box_x);
  o.box_y = take_number(s, "box_y", o.box_y);
  o.radius = take_number(s, "radius", o.radius);
  o.particle_density = take_number(s, "particle_density", o.particle_density);
  o.permeability_ratio = take_number(s, "permeability_ratio", o.permeability_ratio);
  o.youngs_modulus = take_number(s, "youngs_modulus", o.youngs_modulus);
  o.poisson_ratio = take_number(s, "poisson_ratio", o.poisson_ratio);
  o.max_time = take_number(s, "max_time", o.max_time);
  o.overlap_fraction = take_number(s, "overlap", o.overlap_fraction);
  o.force_factor = take_number(s, "force_factor", o.force_factor);
  o.threshold = take_number(s, "threshold", o.threshold);
  o.window = take_number(s, "window", o.window);
  o.snapshot_every = take_number(s, "snapshot_every", o.snapshot_every);
  o.out = take_word(s, "out", o.out);
  require_all_used(s);
  require(seed_scene.count(o.fraction) || o.particles > 0, "fraction", o.fraction,
          "must be 5, 10, 20 or 30 (or give particles)");
  require(
      o.model == "mutual" || o.model == "fixed" || o.model == "tabulated" || o.model == "tabulated-mutual",
      "model", o.model, "must be mutual, fixed, tabulated or tabulated-mutual");
  require(o.field > 0, "field", o.field, "must be positive [A/m]");
  require(o.viscosity > 0, "viscosity", o.viscosity, "must be positive [Pa s]");
  require(o.max_time > 0, "max_time", o.max_time, "must be positive [s]");
  return o;
}

int main(int argc, char** argv) {
  try {
    scene_command_line cli(
        "chain_formation",
        "Chain formation in the seed's periodic MR-fluid monolayer (Sec. 6.1), free-draining or "
        "with the fluid resolved (PSM), to the steady state.",
        MRFLUID_DEFAULT_SCENE);
    add_keys(cli);
    std::vector<std::string> table;
    cli.app()
        .add_option("--table", table,
                    "print the response times of finished runs (folders) against the seed's")
        ->expected(1, -1);
    const auto settings = cli.parse(argc, argv);
    if (!settings) return cli.exit_code();
    if (!table.empty()) return print_table(table);
    options o = take_options(*settings);
    const bool tabulated = o.model == "tabulated" || o.model == "tabulated-mutual";
    if (!(o.force_factor > 0)) o.force_factor = tabulated ? 1.5 : 6.0;
    const auto [seed_n, seed_time] =
        seed_scene.count(o.fraction) ? seed_scene.at(o.fraction) : std::pair{0, 0.0};
    const int n = o.particles > 0 ? static_cast<int>(o.particles) : seed_n;
    fs::create_directories(o.out);
    write_scene_file(fs::path(o.out) / "scene.json", *settings);  // rerun: --scene out/scene.json

    // ---- the scene -------------------------------------------------------------------------
    const double R = o.radius, rho = o.particle_density, eta = o.viscosity, H0 = o.field;
    const double mu_f = 4e-7 * pi;
    // The time options are given for the seed's fluid and field; at another H0 or eta they scale
    // with the magnetic time t_m = eta / (mu_f beta^2 H0^2), so that the same dimensionless run is
    // made (the seed's Sec. 6.1 closing remark: the response time in units of t_m is independent of
    // H0 and eta).
    const double time_scale = (eta / 0.1) * (1.33e4 / H0) * (1.33e4 / H0);
    o.max_time *= time_scale;
    o.window *= time_scale;
    o.snapshot_every *= time_scale;
    const periodic_box<2> box(V2(0, 0), V2(o.box_x, o.box_y), {true, true});
    particle_set<2> p;
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> ux(0, box.length().x()), uy(0, box.length().y());
    {
      cell_list<2> cells(box, 2 * R);
      while (p.size() < static_cast<std::size_t>(n)) {
        const V2 x(ux(rng), uy(rng));
        bool ok = true;
        for (std::size_t k = 0; k < p.size() && ok; ++k)
          ok = box.minimum_image(p.position[k], x).norm() >= 2 * R;
        if (ok) p.add(x, R, rho);
      }
    }
    magnetic_properties<2> mp;
    mp.mu_f = mu_f;
    mp.mu_p = o.permeability_ratio * mu_f;
    mp.H0 = V2(0, H0);
    const double m0 = mp.C_p(R) * H0, x = mp.beta() / 8;
    const double f_fixed = 6 * mu_f * m0 * m0 / (4 * pi * std::pow(2 * R, 4));  // touching, fixed dipoles
    const double f_mutual = f_fixed / ((1 - 2 * x) * (1 - 2 * x));              // mutual (16/9 at chi -> inf)
    double f_pair = f_mutual;                                 // the chosen model's touching attraction
    const double contact_gap = physical_scene{}.closest_gap;  // the gap the planner sizes contacts at
    any_model magnet = [&]() -> any_model {
      if (o.model == "fixed") {
        f_pair = f_fixed;
        return fixed_dipole<2>({mp, o.cutoff_radii, 0.0});
      }
      if (tabulated) {
        const double r_t = 4.0;  // exact two-body near field below 4R, point dipoles beyond
        two_sphere_table t = cached_two_sphere_table(
            o.table_file, static_cast<double>(mp.permeability_ratio()), r_t, &std::cout);
        // the contact attraction is held at the planner's closest gap (1e-3 R), for which the
        // contact and step are sized: the exact touching force is 165x larger at mu_r = 2000
        f_pair = f_fixed * t(2.0 + contact_gap).f_par;
        if (o.model == "tabulated") {
          tabulated_fixed::params tp;
          tp.magnetic = mp;
          tp.cutoff_radii = o.cutoff_radii;
          tp.table_cutoff_radii = r_t;
          tp.contact_gap = contact_gap;
          return tabulated_fixed(tp, std::move(t));
        }
        tabulated_mutual::params tp;
        tp.magnetic = mp;
        tp.cutoff_radii = o.cutoff_radii;
        tp.table_cutoff_radii = r_t;
        tp.contact_gap = contact_gap;
        tp.failure = on_failure::fall_back;
        return tabulated_mutual(tp, std::move(t));
      }
      return mutual_dipole<2>({mp, o.cutoff_radii, 0.0, on_failure::fall_back}, gauss_seidel{{1e-5, 200}});
    }();
    const double rc = std::visit([&](const auto& m) { return m.cutoff(p); }, magnet);

    // ---- contact softening and time step: the scene planner, free-draining -------------------
    physical_scene scene;
    scene.box = {box.length().x(), box.length().y(), 0.0};
    scene.particles = static_cast<std::size_t>(n);
    scene.radius = R;
    scene.particle_density = rho;
    scene.youngs_modulus = o.youngs_modulus;
    scene.poisson_ratio = o.poisson_ratio;
    scene.viscosity = eta;
    scene.mu_f = mu_f;
    scene.permeability_ratio = static_cast<double>(mp.permeability_ratio());
    scene.field = H0;
    scene.duration = o.max_time;
    plan_bounds bounds;
    bounds.overlap = o.overlap_fraction;
    bounds.load_factor = bounds.load_factor_tabulated = o.force_factor;
    plan_choices choices;
    choices.hydrodynamics = o.resolved ? hydrodynamics_choice::resolved : hydrodynamics_choice::free_draining;
    choices.magnetic = o.model == "fixed"              ? magnetic_choice::fixed
                       : o.model == "tabulated"        ? magnetic_choice::tabulated
                       : o.model == "tabulated-mutual" ? magnetic_choice::tabulated_mutual
                                                       : magnetic_choice::mutual;
    const scene_plan plan = plan_scene(scene, bounds, choices);
    const double f_max = plan.max_load;
    const double nu = o.poisson_ratio, E_iron = o.youngs_modulus;
    const double E = plan.youngs_modulus;
    stokes_drag<> drag({eta});
    const double gamma = drag.translational_coefficient(R);
    const double dt = plan.time_step;  // 0.15 gamma / k, see the header
    const double t_relax = drag.response_time(p, 0);
    {
      std::ofstream f(fs::path(o.out) / "plan.txt");
      plan.write_record(f);
    }
    if (o.resolved) plan.print(std::cout);
    std::printf("  threads: %d (OMP_NUM_THREADS; the results do not depend on it)\n",
                mrfluid::thread_count());

    dem_params<double> dp;
    dp.allow_above_critical_time_step =
        true;  // Eq. 2.10 is an inertial limit; the overdamped one is 2 gamma / k
    dp.max_overlap = 0.2;
    dp.skin_fraction = 0.5;

    std::printf(
        "chain formation: %d %% area fraction, %d particles, seed %u, magnetic model %s, H0 = %.4g A/m, "
        "eta = %.3g Pa s (t_m = %.4g s)\n",
        o.fraction, n, o.seed, o.model.c_str(), H0, eta, plan.scene.magnetic_time());
    std::printf(
        "  m0 = %.4e A m^2, touching attraction: fixed %.4e N, mutual %.4e N, this model %.4e N\n"
        "  F_max = %.3g x %.4e N = %.4e N\n",
        m0, f_fixed, f_mutual, f_pair, o.force_factor, f_pair, f_max);
    std::printf("  contact: E = %.4e Pa (iron %.3g Pa, softened %.3g x), nu = %.2f, target overlap %.3g R\n",
                E, E_iron, E_iron / E, nu, o.overlap_fraction);
    std::printf("  drag gamma = %.4e kg/s, m/gamma = %.3g s; dt = %.4e s; r_c = %.3g R\n", gamma, t_relax, dt,
                rc / R);

    // ---- run: the coupled stepper for the chosen magnetic model: without a fluid lattice, or on
    // the planned PSM lattice (plan/planned_stepper.hpp) from the same start ----------------------
    return std::visit(
        [&](const auto& model) {
          using model_t = std::decay_t<decltype(model)>;
          if (o.resolved) {
            particle_set<2> q;  // the same start, at the plan's (mass-scaled) density
            for (std::size_t i = 0; i < p.size(); ++i)
              q.add(p.position[i], p.radius[i], plan.particle_density);
            return with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
              auto sys = make_planned_stepper<Psm>(plan, std::move(q), model);
              return run_scene(sys, o, plan, box, mp, n, seed_time, dt, E, f_max, R);
            });
          }
          using stepper_t = coupled_stepper<no_lattice<2>, no_collision, hertz<double>, model_t, overdamped<>,
                                            stokes_drag<>>;
          dem_system<2, hertz<double>, overdamped<>> dem0(p, box, hertz<double>({E, nu}), overdamped<>(drag),
                                                          dp);
          magnetic_interaction<model_t> magnetism(model, box, dem0.particles(), 0.5 * R);  // skin R / 2
          stepper_t sys(std::move(dem0), std::move(magnetism), drag, dt);
          return run_scene(sys, o, plan, box, mp, n, seed_time, dt, E, f_max, R);
        },
        magnet);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chain_formation: %s\n", e.what());
    return 2;
  }
}
