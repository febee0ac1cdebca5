mrfluid_add_test(NAME validation_dem SOURCES test_collisions.cpp test_stability.cpp test_collision_substepping.cpp
  LABELS validation TIMEOUT 120)
mrfluid_add_test(NAME validation_dem_friction SOURCES test_friction.cpp LABELS validation TIMEOUT 120)
