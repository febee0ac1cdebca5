// Must not compile: the overdamped (inertialess) integrator with a resolved fluid.
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/lattice/D2Q9.hpp>

int main() {
  using namespace mrfluid;
  using stepper = coupled_stepper<D2Q9, psm<>, hertz<double>, no_magnetism, overdamped<>, resolved_lattice>;
  return sizeof(stepper) > 0 ? 0 : 1;
}
