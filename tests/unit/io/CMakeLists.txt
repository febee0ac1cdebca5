mrfluid_add_test(NAME unit_io_vtk SOURCES test_vtk.cpp)
mrfluid_add_test(NAME unit_io_checkpoint SOURCES test_checkpoint.cpp)
# issue 16: every byte of a small checkpoint corrupted; each load restores exactly or refuses
mrfluid_add_test(NAME unit_io_corruption SOURCES test_checkpoint_corruption.cpp test_io_bad_input.cpp TIMEOUT 300)
# issue 16: CSV and text outputs written to a temporary name and renamed on commit()
mrfluid_add_test(NAME unit_io_atomic_file SOURCES test_atomic_file.cpp)
# issue 13: a particle state that one run writes and the next loads
mrfluid_add_test(NAME unit_io_particle_state SOURCES test_particle_state.cpp)
# issue 17: the files unit_io_vtk and unit_io_corruption wrote, read back with the real VTK readers (python3-vtk9)
set_tests_properties(unit_io_vtk unit_io_corruption PROPERTIES FIXTURES_SETUP vtk_files)
# Debian's python3 first: python3-vtk9 is installed for it, not for another python3 on the PATH
find_program(MRFLUID_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MRFLUID_SYSTEM_PYTHON python3 REQUIRED)
add_test(NAME unit_io_vtk_readback COMMAND ${MRFLUID_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vtk_readback.py)
set_tests_properties(unit_io_vtk_readback PROPERTIES FIXTURES_REQUIRED vtk_files LABELS unit TIMEOUT 120)
