// The fixed-dipole scene of bench/lammps_dipole.py, run from a state file so that mrfluid and LAMMPS
// start from the same particles: spheres in a periodic cube (R = 1.5 um, rho = 7000 kg/m^3) with
// fixed point dipoles m = C_p H0 (mu_f = mu_0, mu_p = 2000 mu_f, H0 = 1.33e4 A/m along z, cutoff
// r_c = 4 R) and undamped, frictionless Hertz contacts (E = 1.2e7 Pa, nu = 0.29), advanced by the
// full step a user pays for: coupled_stepper without a fluid lattice (contacts, magnetism, velocity
// Verlet, both neighbour lists: contacts skin 0.2 R, magnetism R / 4), one thread.
//
//   mrfluid_peer_dipole_packing STATE.csv BOX_LENGTH DT WARMUP STEPS FINAL.csv [--no-magnetism | --mutual]
//                               [--switch S] [--predictor K]
//
// STATE.csv: one particle per line, "x,y,z,vx,vy,vz" [m, m/s] (no header). DT <= 0: the recommended
// step (0.1 of the critical one at the characteristic overlap 0.01 R). Runs WARMUP steps, then times
// STEPS steps, writes the final "x,y,z,vx,vy,vz" (17 digits) and prints "dt <s>",
// "particle_steps_per_s <value>", "contacts_per_particle <value>" (averaged over the timed steps),
// "magnetic_pairs_per_particle <start> <end>" (pairs within r_c), the neighbour-list rebuilds
// in the timed steps and "moment <A m^2>" (|m|, for the peer's input). --no-magnetism: the same
// run with the magnetic slot empty (contacts and integration alone), to split the step's cost; the
// spheres then drift instead of forming chains, so it has fewer contacts and list rebuilds.
// --mutual: the same scene with mutual dipoles (mutual_dipole<3>, Gauss-Seidel warm-started to the
// relative residual 1e-6, as bench/magnetic.cpp): the cost of the mutual model's full step against
// the fixed one's (LAMMPS has no mutual dipoles to compare with). --switch S: the dipole
// interaction switched off smoothly from S r_c to r_c (params.switch_start, fixed or mutual);
// --predictor K: the mutual model's warm start extrapolated from its last K + 1 solutions
// (params.predictor_order). Both are off by default (the seed's sharp cutoff, the last moments).
//
// E is iron's 200 GPa softened as the scene planner softens it for fixed dipoles (six times the
// touching attraction presses a contact by 0.01 R: E = 1.217e7 Pa, rounded), so that the step
// resolves the contacts the magnetic forces make rather than iron's much faster ones.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <mrfluid/core/parallel.hpp>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/gauss_seidel.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>

namespace {

using v3 = Eigen::Vector3d;
constexpr double R = 1.5e-6, rho = 7000, E = 1.2e7, nu = 0.29, rc = 4 * R;

mrfluid::particle_set<3> read_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  mrfluid::particle_set<3> p;
  long number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.empty()) continue;
    std::istringstream s(line);
    double x, y, z, vx, vy, vz;
    char c1, c2, c3, c4, c5;
    if (!(s >> x >> c1 >> y >> c2 >> z >> c3 >> vx >> c4 >> vy >> c5 >> vz) || c1 != ',' || c2 != ',' ||
        c3 != ',' || c4 != ',' || c5 != ',' || !(s >> std::ws).eof())
      throw std::runtime_error(path + ":" + std::to_string(number) + ": expected \"x,y,z,vx,vy,vz\", got \"" +
                               line + "\"");
    p.add_with_mass(v3(x, y, z), R, m, v3(vx, vy, vz));
  }
  if (p.empty()) throw std::runtime_error(path + ": no particles");
  return p;
}

double number(const char* text, const char* name) {
  std::istringstream s(text);
  double v;
  if (!(s >> v) || !(s >> std::ws).eof())
    throw std::runtime_error(std::string(name) + ": expected a number, got \"" + text + "\"");
  return v;
}

// Pairs closer than r_c per particle (a fresh search: the magnetic list exists only after a step).
double pairs_per_particle(const mrfluid::particle_set<3>& q, const mrfluid::periodic_box<3>& box) {
  std::vector<mrfluid::index_pair> found;
  mrfluid::cell_list<3>(box, rc).find_pairs(q.position, found);
  double pairs = 0;
  for (const auto& pr : found)
    if (box.minimum_image(q.position[pr.i], q.position[pr.j]).norm() < rc) ++pairs;
  return pairs / double(q.size());
}

struct options {
  double switch_start = 1;
  int predictor_order = 0;
};

template <class Magnetic>
int run(char** argv, const options& opt) {
  using stepper_t = mrfluid::coupled_stepper<mrfluid::no_lattice<3>, mrfluid::no_collision, mrfluid::hertz<>,
                                             Magnetic, mrfluid::velocity_verlet, mrfluid::no_hydrodynamics>;
  using dem_t = typename stepper_t::dem_type;
  const double L = number(argv[2], "BOX_LENGTH"), dt = number(argv[3], "DT");
  const double warmup_n = number(argv[4], "WARMUP"), steps_n = number(argv[5], "STEPS");
  if (!(L > 0)) throw std::runtime_error("BOX_LENGTH must be positive, got " + std::string(argv[2]));
  if (!(warmup_n >= 0 && steps_n >= 0 && warmup_n == std::floor(warmup_n) && steps_n == std::floor(steps_n)))
    throw std::runtime_error("WARMUP and STEPS must be whole numbers >= 0");
  const long warmup = static_cast<long>(warmup_n), steps = static_cast<long>(steps_n);
  const mrfluid::periodic_box<3> box(v3::Zero(), v3::Constant(L), {true, true, true});
  const mrfluid::hertz<> law({E, nu});
  dem_t dem(read_state(argv[1]), box, law);
  const double h = dt > 0 ? dt : dem.recommended_time_step();

  auto mp = mrfluid::magnetic_properties<3>::seed();  // mu_f = mu_0, H0 = 1.33e4 A/m along z
  mp.mu_p = 2000 * mp.mu_f;                           // as bench/magnetic.cpp
  const double moment = mp.primary_moment(R).norm();
  typename stepper_t::magnetic_type magnet{};
  if constexpr (std::is_same_v<Magnetic, mrfluid::fixed_dipole<3>>) {
    typename mrfluid::fixed_dipole<3>::params fp{{mp, rc / R, 0.0}};
    fp.switch_start = opt.switch_start;
    magnet = mrfluid::fixed_dipole<3>(fp);
  } else if constexpr (stepper_t::has_magnetism) {
    mrfluid::gauss_seidel solver;
    solver.prm.tolerance = 1e-6;
    typename Magnetic::params mutual{{mp, rc / R, 0.0}, mrfluid::on_failure::throw_error};
    mutual.switch_start = opt.switch_start;
    mutual.predictor_order = opt.predictor_order;
    magnet = Magnetic(mutual, solver);
  }
  stepper_t sys(std::move(dem), std::move(magnet), {}, h);

  const auto magnetic_rebuilds = [&sys] {
    if constexpr (stepper_t::has_magnetism) {
      return sys.magnetism().pairs().rebuilds();
    } else {
      return std::size_t{0};
    }
  };
  const double pairs_start = pairs_per_particle(sys.particles(), box);
  for (long k = 0; k < warmup; ++k) sys.step();
  const std::size_t contact_rebuilds0 = sys.dem().neighbours().rebuilds(),
                    magnetic_rebuilds0 = magnetic_rebuilds();
  const auto solver_iterations = [&sys] {
    if constexpr (stepper_t::has_magnetism) {
      return double(sys.magnetism().iterations());
    } else {
      return 0.0;
    }
  };
  const double iterations0 = solver_iterations();
  double contacts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    sys.step();
    contacts += double(sys.dem().contacts());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const auto& q = sys.particles();
  std::ofstream out(argv[6]);
  out.precision(17);
  for (std::size_t i = 0; i < q.size(); ++i)
    out << q.position[i].x() << ',' << q.position[i].y() << ',' << q.position[i].z() << ','
        << q.velocity[i].x() << ',' << q.velocity[i].y() << ',' << q.velocity[i].z() << '\n';
  if (!out) throw std::runtime_error(std::string("cannot write ") + argv[6]);
  const double n = double(q.size()), timed = double(std::max(steps, 1L));
  std::printf(
      "dt %.17g\nparticle_steps_per_s %.6g\nseconds %.6g\ncontacts_per_particle %.4g\n"
      "magnetic_pairs_per_particle %.4g %.4g\ncontact_rebuilds %zu\nmagnetic_rebuilds %zu\nmoment %.17g\n"
      "solver_iterations_per_step %.4g\n",
      h, seconds > 0 ? n * double(steps) / seconds : 0.0, seconds, contacts / (timed * n), pairs_start,
      pairs_per_particle(q, box), sys.dem().neighbours().rebuilds() - contact_rebuilds0,
      magnetic_rebuilds() - magnetic_rebuilds0, moment, (solver_iterations() - iterations0) / timed);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model;
  options opt;
  bool usage = argc < 7;
  for (int k = 7; k < argc && !usage; ++k) {
    const std::string a = argv[k];
    if ((a == "--no-magnetism" || a == "--mutual") && model.empty()) {
      model = a;
    } else if ((a == "--switch" || a == "--predictor") && k + 1 < argc) {
      const double v = number(argv[++k], a.c_str());
      if (a == "--switch") opt.switch_start = v;
      if (a == "--predictor") opt.predictor_order = static_cast<int>(v);
    } else {
      usage = true;
    }
  }
  if (usage) {
    std::fprintf(stderr,
                 "usage: %s STATE.csv BOX_LENGTH DT WARMUP STEPS FINAL.csv [--no-magnetism | --mutual] "
                 "[--switch S] [--predictor K]\n",
                 argv[0]);
    return 2;
  }
  try {
    const mrfluid::thread_count_scope one(1);  // the peer runs on one core
    if (model == "--no-magnetism") return run<mrfluid::no_magnetism>(argv, opt);
    if (model == "--mutual") return run<mrfluid::mutual_dipole<3>>(argv, opt);
    return run<mrfluid::fixed_dipole<3>>(argv, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mrfluid_peer_dipole_packing: %s\n", e.what());
    return 1;
  }
}
