mrfluid_add_test(NAME unit_observe SOURCES test_chains.cpp test_energy_drift.cpp test_wall_stress.cpp test_plateau.cpp TIMEOUT 60)
