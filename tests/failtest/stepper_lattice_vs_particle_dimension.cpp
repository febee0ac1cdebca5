// Must not compile: a D2Q9 lattice with a 3D magnetic model (3D particles).
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>

int main() {
  using namespace mrfluid;
  using stepper =
      coupled_stepper<D2Q9, psm<bgk, psm_weighting::noble_torczynski, psm_solid::noble_torczynski>,
                      hertz<double>, fixed_dipole<3>, central_difference, resolved_lattice>;
  return sizeof(stepper) > 0 ? 0 : 1;
}
