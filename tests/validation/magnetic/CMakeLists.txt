mrfluid_add_test(NAME validation_magnetic SOURCES test_two_spheres.cpp test_solvers.cpp test_truncation.cpp LABELS validation TIMEOUT 120)
