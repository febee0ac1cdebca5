// Downstream use: include the umbrella header and instantiate library types.
#include <cstdio>
#include <mrfluid/mrfluid.hpp>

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
  const bool fluid_ok = fluid.total_mass() > 63.999 && fluid.total_mass() < 64.001;
  return box.volume() == 1.0 && fluid_ok ? 0 : 1;
}
