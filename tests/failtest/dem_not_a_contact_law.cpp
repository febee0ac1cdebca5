// Must not compile: a law without normal_force / stiffness / damping is not a ContactLaw.
#include <mrfluid/dem/dem_system.hpp>

struct spring_without_force {
  using real = double;
  struct params {
    double k;
  };
  explicit spring_without_force(const params&) {}
};

int main() { return int(sizeof(mrfluid::dem_system<2, spring_without_force>)); }
