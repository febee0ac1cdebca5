mrfluid_add_test(NAME unit_lattice SOURCES test_lattice.cpp LABELS unit TIMEOUT 60)
