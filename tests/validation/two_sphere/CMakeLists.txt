mrfluid_add_test(NAME test_two_sphere_many_body SOURCES test_many_body.cpp LABELS validation TIMEOUT 300)
