mrfluid_add_test(NAME unit_units SOURCES test_units.cpp)
