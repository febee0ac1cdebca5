mrfluid_add_test(NAME unit_observe SOURCES test_chains.cpp test_energy_drift.cpp test_wall_stress.cpp TIMEOUT 60)
