mrfluid_add_test(NAME validation_integrate SOURCES test_integrators.cpp LABELS validation TIMEOUT 120)
