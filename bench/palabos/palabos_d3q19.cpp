// The Palabos side of bench/palabos_lbm.py in 3D: D3Q19 BGK (double) on a fully periodic N^3
// lattice, tau = 0.8, started at equilibrium with rho = 1, u_x = 0.05 sin(2 pi y / N),
// u_y = 0.05 sin(2 pi x / N), u_z = 0 (bench/lbm.cpp's BM_library scene; mrfluid's side is
// bench/peers/fluid_periodic.cpp --d3q19). palabos_d2q9.cpp's twin: the same calls in 3D.
//
//   palabos_d3q19 N WARMUP STEPS FINAL.txt
//
// MultiBlockLattice3D<double, D3Q19Descriptor> (one block, one MPI rank), BGKdynamics, fully
// periodic, lattice.collideAndStream(), the statistics reduction off; the same collision-free first
// step as palabos_d2q9.cpp (its comment gives the time convention). Prints "MLUPS <value>" and
// writes "ux uy uz" of every node (17 digits), node x + N (y + N z) on that line.
#include "palabos3D.h"
// The template code, compiled here with this program's flags: palabos3D.hh without multiGrid, whose
// CopyFineToCoarseWithFiltering3D::operator= (a three-argument vector::assign, unused here) GCC 12
// refuses.
#include <algorithm/headers3D.hh>
#include <atomicBlock/headers3D.hh>
#include <basicDynamics/headers3D.hh>
#include <boundaryCondition/headers3D.hh>
#include <coProcessors/headers3D.hh>
#include <complexDynamics/headers3D.hh>
#include <core/headers3D.hh>
#include <dataProcessors/headers3D.hh>
#include <io/headers3D.hh>
#include <latticeBoltzmann/headers3D.hh>
#include <multiBlock/headers3D.hh>
#include <parallelism/headers3D.hh>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <string>
#include "palabos_run.hpp"

using namespace plb;

typedef double T;
#define DESCRIPTOR descriptors::D3Q19Descriptor

namespace {

/// The initial state: rho = 1 and the crossed shear waves of bench/lbm.cpp, no flow along z.
struct shear_waves {
  plint n;
  void operator()(plint x, plint y, plint, T& rho, Array<T, 3>& u) const {
    const double k = 6.283185307179586 / double(n);
    rho = 1.0;
    u[0] = 0.05 * std::sin(k * double(y));
    u[1] = 0.05 * std::sin(k * double(x));
    u[2] = 0.0;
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

    MultiBlockLattice3D<T, DESCRIPTOR> lattice(n, n, n, new BGKdynamics<T, DESCRIPTOR>(0.0));
    const double seconds = palabos_run::run(lattice, shear_waves{n}, omega, warmup, steps);

    std::ofstream out(argv[4]);
    if (!out) throw std::runtime_error(std::string("cannot write ") + argv[4]);
    out.precision(17);
    Array<T, 3> u;
    for (plint z = 0; z < n; ++z)
      for (plint y = 0; y < n; ++y)
        for (plint x = 0; x < n; ++x) {
          lattice.get(x, y, z).computeVelocity(u);
          out << u[0] << ' ' << u[1] << ' ' << u[2] << '\n';
        }
    std::printf("MLUPS %.6g\n", double(n) * double(n) * double(n) * double(steps) / seconds * 1e-6);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "palabos_d3q19: %s\n", e.what());
    return 1;
  }
}
