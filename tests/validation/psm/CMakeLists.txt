mrfluid_add_test(NAME validation_psm_drag SOURCES test_psm_drag.cpp LABELS validation TIMEOUT 120)
mrfluid_add_test(NAME validation_psm_moving SOURCES test_psm_moving.cpp LABELS validation TIMEOUT 300)
mrfluid_add_test(NAME validation_psm_drag_sweep SOURCES test_psm_drag_sweep.cpp LABELS long TIMEOUT 1800)
mrfluid_add_test(NAME validation_psm_sphere_array SOURCES test_psm_sphere_array.cpp LABELS validation TIMEOUT 300)
