mrfluid_add_test(NAME validation_dem SOURCES test_collisions.cpp test_stability.cpp test_collision_substepping.cpp
  LABELS validation TIMEOUT 120)
