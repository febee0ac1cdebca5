mrfluid_add_test(NAME unit_core SOURCES test_errors.cpp test_box.cpp test_core_bad_input.cpp test_block_split.cpp)
mrfluid_add_test(NAME unit_units SOURCES test_units.cpp)
