mrfluid_add_test(NAME unit_dem_cell_list SOURCES test_cell_list.cpp test_pair_loop.cpp TIMEOUT 60)
mrfluid_add_test(NAME unit_dem SOURCES test_contact.cpp test_bad_input.cpp test_collision_substepping.cpp test_dem_hardening.cpp
  test_friction.cpp TIMEOUT 60)
# its own program: it replaces the global operator new to count allocations
mrfluid_add_test(NAME unit_dem_no_allocation SOURCES test_no_allocation.cpp TIMEOUT 60)
