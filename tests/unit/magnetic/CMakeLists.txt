mrfluid_add_test(NAME unit_magnetic SOURCES test_dipole.cpp test_models.cpp test_magnetic_bad_input.cpp test_smooth_switch.cpp LABELS unit TIMEOUT 60)
mrfluid_add_test(NAME test_two_sphere SOURCES test_two_sphere.cpp LABELS unit TIMEOUT 120)
mrfluid_add_test(NAME test_cutoff_tabulated SOURCES test_cutoff_tabulated.cpp test_table_files.cpp LABELS unit TIMEOUT 120)
