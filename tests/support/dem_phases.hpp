// Test support: one dem_system step with extra forces, written out as the driver phases
// (dem/dem_system.hpp): what coupled_stepper does with its magnetic and fluid forces, here with a
// test's own force (gravity, a magnetic model driven by hand).
#pragma once

namespace mrfluid::test {

/// One step of size dt; extra(particles) ADDS forces after the contact forces (also at the
/// initial state, before the first step).
template <class System, class Extra>
void step_with(System& sys, typename System::real dt, Extra&& extra) {
  if (!sys.forces_ready()) {
    sys.evaluate_initial_contacts();
    extra(sys.particles());
    sys.complete_initial_forces();
  }
  sys.advance(dt);
  sys.evaluate_contacts();
  extra(sys.particles());
  sys.finish_step(dt);
}

}  // namespace mrfluid::test
