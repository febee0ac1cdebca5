// Must not compile: int is not a lattice descriptor.
#include <mrfluid/lbm/fluid.hpp>

int main() { return int(sizeof(mrfluid::lattice_fluid<int>)); }
