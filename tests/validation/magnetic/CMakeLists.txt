mrfluid_add_test(NAME validation_magnetic SOURCES test_two_spheres.cpp test_solvers.cpp test_truncation.cpp LABELS validation TIMEOUT 120)
mrfluid_add_test(NAME test_two_sphere_many_body SOURCES test_many_body.cpp LABELS validation TIMEOUT 300 COST 23)
