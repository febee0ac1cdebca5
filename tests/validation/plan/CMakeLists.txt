mrfluid_add_test(NAME validation_plan_invariance SOURCES test_plan_invariance.cpp LABELS validation extended COST 35 FULL_OPT)
target_include_directories(validation_plan_invariance PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../unit/plan)
