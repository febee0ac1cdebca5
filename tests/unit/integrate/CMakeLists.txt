mrfluid_add_test(NAME unit_integrate SOURCES test_integrators.cpp test_overdamped.cpp TIMEOUT 60)
