// The fluid sweeps on threads: both streaming schemes, walls with a moving plate, a body force,
// D2Q9 and D3Q19, BGK and TRT give the same populations and wall forces bit for bit with 1, 2 and
// 3 threads (each node is written by its own row's chunk with the serial arithmetic; the momentum
// exchange sums fixed blocks of a wall's rows).
#include <doctest/doctest.h>

#include <cmath>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/trt.hpp>

#include "thread_runs.hpp"

using namespace mrfluid;

namespace {

// A non-trivial start: a density wave and a shear wave, walls across y (the top one moving), a
// body force along x; an odd number of steps ends the AA scheme on its streaming step.
template <class Fluid>
std::string run(int threads, typename Fluid::params p, std::size_t steps) {
  const thread_count_scope scope(threads);
  Fluid f(p);
  f.initialize([&](const typename Fluid::coordinates& x) {
    typename Fluid::state s{};
    s.rho = 1.0 + 0.01 * std::sin(0.3 * double(x[0]) + 0.2 * double(x[1]));
    s.u[0] = 0.02 * std::cos(0.1 * double(x[1]));
    s.u[1] = 0.01 * std::sin(0.15 * double(x[0]));
    return s;
  });
  for (std::size_t k = 0; k < steps; ++k) f.step();
  std::string bytes = thread_runs::fluid_bytes(f, "fluid");
  for (std::size_t side = 0; side < 2; ++side) {  // the momentum exchange on both walls
    const auto force = f.wall_force(1, side);
    CHECK(force[0] != 0.0);  // the moving wall drags: a force to compare, not zeros
    bytes.append(reinterpret_cast<const char*>(force.data()), sizeof(force));
  }
  return bytes;
}

template <class Fluid>
void same_for_every_thread_count(const typename Fluid::params& p) {
  thread_runs::same_for_every_thread_count([&](int t) { return run<Fluid>(t, p, 11); });
}

}  // namespace

TEST_CASE("threads: D2Q9 BGK, two lattices and AA, walls and a body force: bit for bit for 1-3 threads") {
  fluid_params<2, double> p;
  p.extent = {160, 96};  // 15360 nodes: 3 chunks of >= 4096
  p.tau = 0.8;
  p.body_force = {1e-6, 0.0};
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.02, 0.0};
  same_for_every_thread_count<lattice_fluid<D2Q9, bgk, double>>(p);
  same_for_every_thread_count<lattice_fluid<D2Q9, bgk, double, aa_pattern>>(p);
}

TEST_CASE("threads: D3Q19 TRT, two lattices and AA, walls: bit for bit for 1-3 threads") {
  fluid_params<3, double> p;
  p.extent = {24, 24, 30};
  p.tau = 0.9;
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.02, 0.0, 0.01};
  same_for_every_thread_count<lattice_fluid<D3Q19, trt, double>>(p);
  same_for_every_thread_count<lattice_fluid<D3Q19, trt, double, aa_pattern>>(p);
}

TEST_CASE("threads: D3Q19 walls with 1100 rows in each: the momentum exchange bit for bit for 1-3 threads") {
  fluid_params<3, double> p;
  p.extent = {8, 24, 1100};  // a wall face of 1100 rows of 8 nodes: split over the threads (>= 2 x 512 rows)
  p.tau = 0.9;
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.02, 0.0, 0.01};
  same_for_every_thread_count<lattice_fluid<D3Q19, bgk, double, aa_pattern>>(p);
}
