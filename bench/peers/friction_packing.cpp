// The friction scene of bench/lammps_friction.py, run from a state file so that mrfluid and LAMMPS
// start from the same particles: a periodic 2D packing of spheres (R = 1 mm, rho = 7800 kg/m^3) with
// Hertz-Mindlin friction (E = 0.2 GPa, nu = 0.3, mu = 0.5, no dashpots), velocity Verlet, skin 0.2 R.
//
//   mrfluid_peer_friction_packing STATE.csv BOX_LENGTH DT WARMUP STEPS FINAL.csv
//
// STATE.csv: one particle per line, "x,y,vx,vy" [m, m/s] (no header). DT <= 0: the recommended
// step (0.1 of the critical one, tangential spring included). Runs WARMUP steps, then times STEPS
// steps, writes the final "x,y,vx,vy,omega_z" (17 digits) and prints "dt <s>",
// "particle_steps_per_s <value>" and "contacts_per_particle <value>".
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>

#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s STATE.csv BOX_LENGTH DT WARMUP STEPS FINAL.csv\n", argv[0]);
    return 2;
  }
  using v2 = Eigen::Vector2d;
  using law_t = mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>>;
  try {
    const double R = 1e-3, rho = 7800, L = std::stod(argv[2]), dt = std::stod(argv[3]);
    const long warmup = std::stol(argv[4]), steps = std::stol(argv[5]);
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    mrfluid::particle_set<2> p;
    std::ifstream in(argv[1]);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      std::istringstream s(line);
      double x, y, vx, vy;
      char c;
      if (!(s >> x >> c >> y >> c >> vx >> c >> vy))
        throw std::runtime_error("bad line in " + std::string(argv[1]) + ": " + line);
      p.add_with_mass(v2(x, y), R, m, v2(vx, vy));
    }
    const law_t law({{2e8, 0.3}, {2e8, 0.3, 0.5}});
    const mrfluid::periodic_box<2> box(v2::Zero(), v2::Constant(L), {true, true});
    mrfluid::dem_system<2, law_t, mrfluid::velocity_verlet> sys(p, box, law);
    const double h = dt > 0 ? dt : sys.recommended_time_step();
    for (long k = 0; k < warmup; ++k) sys.step(h);
    double contacts = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
      sys.step(h);
      contacts += double(sys.contacts());
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::ofstream out(argv[6]);
    out.precision(17);
    const auto& q = sys.particles();
    for (std::size_t i = 0; i < q.size(); ++i)
      out << q.position[i].x() << ',' << q.position[i].y() << ',' << q.velocity[i].x() << ','
          << q.velocity[i].y() << ',' << q.omega[i] << '\n';
    const double n = double(q.size());
    std::printf("dt %.17g\nparticle_steps_per_s %.6g\ncontacts_per_particle %.4g\n", h,
                n * double(steps) / seconds, contacts / (double(steps) * n));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mrfluid_peer_friction_packing: %s\n", e.what());
    return 1;
  }
}
