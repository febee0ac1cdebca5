mrfluid_add_test(NAME unit_io_vtk SOURCES test_vtk.cpp)
mrfluid_add_test(NAME unit_io_checkpoint SOURCES test_checkpoint.cpp)
