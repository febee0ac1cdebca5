// Must not compile: a PSM collision in a scene without particles.
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/lattice/D2Q9.hpp>

int main() {
  using namespace mrfluid;
  using stepper = coupled_stepper<D2Q9, psm<>, no_particles, no_magnetism, no_integrator, no_hydrodynamics>;
  return sizeof(stepper) > 0 ? 0 : 1;
}
