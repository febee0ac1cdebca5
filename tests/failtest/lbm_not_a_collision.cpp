// Must not compile: a collision policy without collide(ctx, f).
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/fluid.hpp>

struct no_collide {};

int main() {
  mrfluid::lattice_fluid<mrfluid::D2Q9, no_collide>::params p;
  return int(p.extent[0]);
}
