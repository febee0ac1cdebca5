mrfluid_add_test(NAME unit_magnetic SOURCES test_dipole.cpp test_models.cpp test_chain_tools.cpp LABELS unit TIMEOUT 60)
