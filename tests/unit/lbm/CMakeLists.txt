mrfluid_add_test(NAME unit_lbm SOURCES test_equilibrium.cpp test_fluid.cpp test_trt.cpp test_fluid_bad_input.cpp LABELS unit TIMEOUT 120)
