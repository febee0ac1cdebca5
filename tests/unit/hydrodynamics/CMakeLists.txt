mrfluid_add_test(NAME unit_hydrodynamics SOURCES test_stokes_drag.cpp TIMEOUT 60)
