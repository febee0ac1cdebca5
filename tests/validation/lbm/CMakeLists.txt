mrfluid_add_test(NAME validation_lbm_poiseuille SOURCES test_poiseuille.cpp LABELS validation TIMEOUT 300)
mrfluid_add_test(NAME validation_lbm_couette SOURCES test_couette.cpp LABELS validation TIMEOUT 300)
mrfluid_add_test(NAME validation_lbm_taylor_green SOURCES test_taylor_green.cpp LABELS validation TIMEOUT 300)
mrfluid_add_test(NAME validation_lbm_conservation SOURCES test_conservation.cpp LABELS validation TIMEOUT 300)
