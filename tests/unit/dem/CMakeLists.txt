mrfluid_add_test(NAME unit_dem_cell_list SOURCES test_cell_list.cpp test_pair_loop.cpp TIMEOUT 60)
mrfluid_add_test(NAME unit_dem SOURCES test_contact.cpp test_bad_input.cpp TIMEOUT 60)
