mrfluid_add_test(NAME unit_bench_reference SOURCES test_reference_lbm.cpp test_roofline.cpp)
target_include_directories(unit_bench_reference PRIVATE ${PROJECT_SOURCE_DIR}/bench)
