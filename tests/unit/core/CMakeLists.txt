mrfluid_add_test(NAME unit_core SOURCES test_errors.cpp test_box.cpp)
