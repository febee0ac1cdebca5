# Must-not-compile tests: each passes when the compiler rejects the source with the given message.
mrfluid_add_failtest(NAME failtest_lbm_not_a_lattice SOURCE lbm_not_a_lattice.cpp
  REGEX "does not satisfy mrfluid::Lattice")
mrfluid_add_failtest(NAME failtest_lbm_wrong_weight SOURCE lbm_wrong_weight.cpp
  REGEX "the lattice breaks a moment invariant")
mrfluid_add_failtest(NAME failtest_lbm_not_a_collision SOURCE lbm_not_a_collision.cpp
  REGEX "does not satisfy mrfluid::CollisionModel")
mrfluid_add_failtest(NAME failtest_dem_not_a_contact_law SOURCE dem_not_a_contact_law.cpp
  REGEX "satisfaction of [^ ]*ContactLaw|does not satisfy [^ ]*ContactLaw")
mrfluid_add_failtest(NAME failtest_dem_not_an_integrator SOURCE dem_not_an_integrator.cpp
  REGEX "satisfaction of [^ ]*Integrator|does not satisfy [^ ]*Integrator")
mrfluid_add_failtest(NAME failtest_stepper_dimension_mismatch SOURCE stepper_lattice_vs_particle_dimension.cpp
  REGEX "magnetic model's dimension differs from the lattice")
mrfluid_add_failtest(NAME failtest_stepper_psm_without_particles SOURCE stepper_psm_without_particles.cpp
  REGEX "a PSM collision needs particles")
mrfluid_add_failtest(NAME failtest_stepper_overdamped_resolved SOURCE stepper_overdamped_in_resolved_fluid.cpp
  REGEX "overdamped integrator is for free-draining scenes")
mrfluid_add_failtest(NAME failtest_respa_without_opening_kick SOURCE respa_without_opening_kick.cpp
  REGEX "the inner integrator needs an opening half kick")
