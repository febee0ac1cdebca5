// The particle loops on threads: integrators, the neighbour search and the contact forces give the
// same state bit for bit with 1, 2 and 3 threads on packings large enough that every loop is split
// (> 2 chunks of pairs and particles), with each magnetic model beside them: fixed and tabulated
// forces, and the mutual solvers (Jacobi, CG and the coloured Gauss-Seidel on threads; the index-order
// Gauss-Seidel on the calling thread).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/tangential.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/conjugate_gradient.hpp>
#include <mrfluid/magnetic/cutoff_tabulated.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/jacobi.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <random>

#include "thread_runs.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;

namespace {

constexpr double R = 1.5e-6;
constexpr int side =
    90;  // 8100 spheres on a jittered square grid, spacing 1.99 R (every neighbour in contact)

particle_set<2> jittered_packing() {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> jitter(-0.02 * R, 0.02 * R), speed(-1e-3, 1e-3);
  particle_set<2> p;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      p.add(V2((i + 0.5) * 1.99 * R + jitter(rng), (j + 0.5) * 1.99 * R + jitter(rng)), R, 7000.0);
      p.velocity.back() = V2(speed(rng), speed(rng));
    }
  }
  return p;
}

periodic_box<2> packing_box() { return {V2(0, 0), V2(side * 1.99 * R, side * 1.99 * R), {true, true}}; }

magnetic_properties<2> field(double mu_r = 2000) {
  magnetic_properties<2> mp;
  mp.mu_f = 4e-7 * 3.141592653589793;
  mp.mu_p = mu_r * mp.mu_f;
  mp.H0 = V2(0, 1.33e4);
  return mp;
}

template <class Integrator, class Magnet>
std::string run(int threads, Magnet magnet, int steps) {
  const thread_count_scope scope(threads);
  using dem_t = dem_system<2, hertz<double>, Integrator>;
  typename dem_t::params dp;
  dp.allow_above_critical_time_step = true;
  const hertz<double> law({2e8, 0.29});
  coupled_stepper<no_lattice<2>, no_collision, hertz<double>, Magnet, Integrator, no_hydrodynamics> s(
      dem_t(jittered_packing(), packing_box(), law, Integrator{}, dp), std::move(magnet), {}, 2e-9);
  for (int k = 0; k < steps; ++k) s.step();
  CHECK(s.particles().force[0].norm() > 0);  // not a trivial pass: the particles push and pull
  return thread_runs::checkpoint_bytes(s, "particles");
}

template <class Integrator, class Magnet>
void same_for_every_thread_count(const Magnet& magnet) {
  thread_runs::same_for_every_thread_count([&](int t) { return run<Integrator>(t, magnet, 12); });
}

// A frictional (Hertz-Mindlin) packing with the magnetism, between two walls that touch the first
// and last rows (every wall spring in use), over enough steps that the pair list is rebuilt
// (the springs found by cursor and, after a rebuild, by key).
std::string frictional_run(int threads) {
  const thread_count_scope scope(threads);
  using law_t = frictional<hertz<double>, mindlin_tangential<double>>;
  using dem_t = dem_system<2, law_t, velocity_verlet>;
  const law_t law(hertz<double>({2e8, 0.29, 0.1}), mindlin_tangential<double>({2e8, 0.29, 0.5, 0.1}));
  typename dem_t::params dp;
  dp.allow_above_critical_time_step = true;
  dp.skin_fraction = 2e-5;  // unused: the contact list follows the magnetic one
  const double top = side * 1.99 * R;
  std::vector<flat_wall<2>> walls{flat_wall<2>::make(V2(0, 0.02 * R), V2(0, 1)),
                                  flat_wall<2>::make(V2(0, top - 0.02 * R), V2(0, -1), V2(0.02, 0))};
  const periodic_box<2> box(V2(0, 0), V2(top, top), {true, false});
  // the magnetic list with a thin skin, which the contact list follows: rebuilt every few steps
  // (~1e-3 m/s, 2 ns steps)
  magnetic_interaction<fixed_dipole<2>> magnetism(fixed_dipole<2>({field(), 4.0, 0.0}), box,
                                                  jittered_packing(), 2e-5 * R);
  coupled_stepper<no_lattice<2>, no_collision, law_t, fixed_dipole<2>, velocity_verlet, no_hydrodynamics> s(
      dem_t(jittered_packing(), box, law, law, walls, velocity_verlet{}, dp), std::move(magnetism), {}, 2e-9);
  for (int k = 0; k < 40; ++k) s.step();
  CHECK(s.dem().neighbours().rebuilds() >= 3);  // springs found by cursor and by key after rebuilds
  double spin = 0;                              // friction turns the spheres (2D: omega is a scalar)
  for (double w : s.particles().omega) spin = std::max(spin, std::abs(w));
  CHECK(spin > 0);
  CHECK(s.dem().walls()[1].force.norm() > 0);  // the walls are touched
  return thread_runs::checkpoint_bytes(s, "frictional");
}

}  // namespace

TEST_CASE(
    "threads: a frictional packing between walls: springs and wall forces bit for bit for 1-3 threads") {
  thread_runs::same_for_every_thread_count(frictional_run);
}

TEST_CASE("threads: a Hertz packing with fixed dipoles, central differences: bit for bit for 1-3 threads") {
  same_for_every_thread_count<central_difference>(fixed_dipole<2>({field(), 4.0, 0.0}));
}

TEST_CASE("threads: a Hertz packing with mutual dipoles, velocity Verlet: bit for bit for 1-3 threads") {
  same_for_every_thread_count<velocity_verlet>(
      mutual_dipole<2>({field(), 4.0, 0.0, on_failure::fall_back}, gauss_seidel{{1e-6, 200}}));
}

TEST_CASE("threads: mutual dipoles by the coloured Gauss-Seidel: bit for bit for 1-3 threads") {
  gauss_seidel coloured{{1e-6, 200}};
  coloured.order = sweep_order::coloured;
  same_for_every_thread_count<velocity_verlet>(
      mutual_dipole<2>({field(), 4.0, 0.0, on_failure::throw_error}, coloured));
}

TEST_CASE(
    "threads: mutual dipoles by CG and by Jacobi, and the cutoff-tabulated model: bit for bit for 1-3 "
    "threads") {
  // mu_r = 20 keeps Jacobi convergent on this dense packing
  same_for_every_thread_count<central_difference>(mutual_dipole<2, double, conjugate_gradient>(
      {field(20), 4.0, 0.0, on_failure::fall_back}, conjugate_gradient{{1e-8, 200}}));
  same_for_every_thread_count<central_difference>(
      mutual_dipole<2, double, jacobi>({field(20), 4.0, 0.0, on_failure::fall_back}, jacobi{{1e-6, 300}}));
  two_sphere_table_params tp;
  tp.table_cutoff = 4.0;
  typename cutoff_tabulated<2>::params cp;
  cp.magnetic = field(5);
  cp.cutoff_radii = 4.0;
  cp.table_cutoff_radii = 4.0;
  same_for_every_thread_count<central_difference>(cutoff_tabulated<2>(cp, two_sphere_table::build(5.0, tp)));
}
