// Downstream use: include the umbrella header and instantiate library types.
#include <cstdio>
#include <mrfluid/mrfluid.hpp>

// run_consumer.cmake builds with the host's own Release flags; mrfluid must not replace them
#ifndef MRFLUID_CONSUMER_HOST_FLAGS
#error "the host's CMAKE_CXX_FLAGS_RELEASE did not reach the compiler"
#endif

// The library's threads come with its target: a consumer of a threaded build runs threaded.
#if defined(MRFLUID_CONSUMER_EXPECT_THREADS)
static_assert(mrfluid::threads_enabled, "mrfluid was built with OpenMP but the consumer did not inherit it");
#else
static_assert(!mrfluid::threads_enabled, "mrfluid was built without OpenMP but the consumer runs threaded");
#endif

int main() {
  const mrfluid::periodic_box<2> box({0.0, 0.0}, {1.0, 1.0}, {true, true});
  std::printf("mrfluid %s consumer: box area %.3f\n", mrfluid::version_string, box.volume());
  // A D2Q9 BGK fluid, stepped a few times: mass is conserved.
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, double>::params fp;
  fp.extent = {8, 8};
  fp.tau = 0.8;
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, double> fluid(fp);
  fluid.run(5);
  std::printf("mrfluid consumer: D2Q9 fluid, %zu nodes, mass %.6f after %zu steps\n", fluid.node_count(),
              fluid.total_mass(), fluid.steps_done());
  // The coupled stepper, instantiated from a downstream project: particles with fixed dipoles and
  // Stokes drag, no fluid lattice (a scene that needs none pays for none).
  using namespace mrfluid;
  static_assert(sizeof(coupled_stepper<D2Q9, psm<>, hertz<double>, mutual_dipole<2>, central_difference,
                                       resolved_lattice>) > 0);
  particle_set<2> p;
  p.add({2e-6, 2e-6}, 1.5e-6, 7000.0);
  p.add({6e-6, 2.2e-6}, 1.5e-6, 7000.0);
  const periodic_box<2> pbox({0.0, 0.0}, {40e-6, 40e-6}, {true, true});
  magnetic_properties<2> mp;
  mp.mu_f = 4e-7 * 3.141592653589793;
  mp.mu_p = 2000 * mp.mu_f;
  mp.H0 = {1.33e4, 0.0};
  using dem_t = dem_system<2, hertz<double>, overdamped<>>;
  dem_t::params dp;
  dp.allow_above_critical_time_step = true;  // overdamped: Eq. 2.10 is an inertial limit
  const stokes_drag<> drag({0.1});
  coupled_stepper<no_lattice<2>, no_collision, hertz<double>, fixed_dipole<2>, overdamped<>, stokes_drag<>>
      chains(dem_t(p, pbox, hertz<double>({7.6e6, 0.29}), overdamped<>(drag), dp), fixed_dipole<2>({mp}),
             drag, 1e-7);
  const double gap0 = (p.position[1] - p.position[0]).norm();
  chains.run(50);
  const double gap1 = (chains.particles().position[1] - chains.particles().position[0]).norm();
  std::printf("mrfluid consumer: two dipoles along the field, centre distance %.4g -> %.4g m\n", gap0, gap1);
  const bool fluid_ok = fluid.total_mass() > 63.999 && fluid.total_mass() < 64.001;
  return box.volume() == 1.0 && fluid_ok && gap1 < gap0 ? 0 : 1;
}
