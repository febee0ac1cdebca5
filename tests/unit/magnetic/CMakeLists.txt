mrfluid_add_test(NAME unit_magnetic SOURCES test_dipole.cpp test_models.cpp LABELS unit TIMEOUT 60)
