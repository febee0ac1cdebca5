mrfluid_add_test(NAME test_two_sphere SOURCES test_two_sphere.cpp LABELS unit TIMEOUT 120)
