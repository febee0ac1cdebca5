mrfluid_add_test(NAME unit_coupling SOURCES test_solid_fraction.cpp test_subcycling_units.cpp LABELS unit)
