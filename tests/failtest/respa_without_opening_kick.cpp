// Must not compile: r-RESPA needs an inner integrator with an opening half kick; central_difference
// keeps its velocities at mid-steps and has none.
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/central_difference.hpp>

int main() { return int(sizeof(mrfluid::respa<mrfluid::central_difference>)); }
