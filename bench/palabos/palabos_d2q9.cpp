// The Palabos side of bench/palabos_lbm.py: D2Q9 BGK (double) on a fully periodic N x N lattice,
// tau = 0.8, started at equilibrium with rho = 1, u_x = 0.05 sin(2 pi y / N), u_y = 0.05 sin(2 pi x / N)
// (bench/lbm.cpp's BM_library scene; bench/peers/fluid_periodic.cpp is mrfluid's side).
//
//   palabos_d2q9 N WARMUP STEPS FINAL.txt
//
// Palabos' standard path: MultiBlockLattice2D<double, D2Q9Descriptor> (one block, one MPI rank),
// BGKdynamics, periodicity().toggleAll(true), lattice.collideAndStream() (its fused, in-place
// collide-and-swap sweep, the only fused step Palabos 1.5 has). The lattice-wide statistics reduction
// is switched off (toggleInternalStatistics(false)): mrfluid computes no averages.
// Runs WARMUP steps, then times STEPS steps; prints "MLUPS <value>" and writes the final velocity
// "ux uy" of every node (17 digits), x fastest: node x + N y on line x + N y.
//
// Time convention: mrfluid's initialisation sets the post-collision populations to equilibrium,
// so its state after n steps is stream (collide stream)^n of the equilibrium; Palabos'
// initializeAtEquilibrium sets the pre-collision populations. One collision-free step (BGK with
// omega = 0 is the identity, exactly) streams them once, untimed, before the runs, so that both
// codes hold the same populations after the same number of steps.
#include "palabos2D.h"
#include "palabos2D.hh"  // the template code, compiled here with this program's flags

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <string>
#include "palabos_run.hpp"

using namespace plb;

typedef double T;
#define DESCRIPTOR descriptors::D2Q9Descriptor

namespace {

/// The initial state: rho = 1 and the crossed shear waves of bench/lbm.cpp.
struct shear_waves {
  plint n;
  void operator()(plint x, plint y, T& rho, Array<T, 2>& u) const {
    const double k = 6.283185307179586 / double(n);
    rho = 1.0;
    u[0] = 0.05 * std::sin(k * double(y));
    u[1] = 0.05 * std::sin(k * double(x));
  }
};

}  // namespace

int main(int argc, char** argv) {
  plbInit(&argc, &argv);
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s N WARMUP STEPS FINAL.txt\n", argv[0]);
    return 2;
  }
  try {
    const plint n = palabos_run::parse_count("N", argv[1], 3);  // Palabos' periodic envelope needs 3 nodes
    const long warmup = palabos_run::parse_count("WARMUP", argv[2], 0),
               steps = palabos_run::parse_count("STEPS", argv[3], 1);
    const T tau = 0.8, omega = 1.0 / tau;  // mrfluid's omega: 1 / tau in double

    MultiBlockLattice2D<T, DESCRIPTOR> lattice(n, n, new BGKdynamics<T, DESCRIPTOR>(0.0));
    const double seconds = palabos_run::run(lattice, shear_waves{n}, omega, warmup, steps);

    std::ofstream out(argv[4]);
    if (!out) throw std::runtime_error(std::string("cannot write ") + argv[4]);
    out.precision(17);
    Array<T, 2> u;
    for (plint y = 0; y < n; ++y)
      for (plint x = 0; x < n; ++x) {
        lattice.get(x, y).computeVelocity(u);
        out << u[0] << ' ' << u[1] << '\n';
      }
    std::printf("MLUPS %.6g\n", double(n) * double(n) * double(steps) / seconds * 1e-6);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "palabos_d2q9: %s\n", e.what());
    return 1;
  }
}
