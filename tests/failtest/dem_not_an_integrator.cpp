// Must not compile: a stepper without the pre_force / post_force split is not an Integrator.
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>

struct one_shot_stepper {
  template <class P>
  void step(P&, double) {}
};

int main() { return int(sizeof(mrfluid::dem_system<2, mrfluid::linear_spring_dashpot<>, one_shot_stepper>)); }
