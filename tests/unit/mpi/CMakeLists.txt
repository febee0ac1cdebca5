# distributed_fluid and distributed_dem against the serial fluid and DEM on 1-4 ranks (mpiexec
# --oversubscribe: more ranks than the machine's cores is fine for a correctness test). Built when
# mrfluid::mpi exists (MRFLUID_MPI).
if(NOT TARGET mrfluid_mpi)
  return()
endif()
add_executable(unit_mpi test_distributed_fluid.cpp test_distributed_dem.cpp test_distributed_coupled.cpp)
target_link_libraries(unit_mpi PRIVATE doctest::doctest mrfluid_dev mrfluid_mpi)
mrfluid_test_optimisation(unit_mpi)
set_property(GLOBAL APPEND PROPERTY mrfluid_test_programs unit_mpi)
# 2t: two ranks of two threads each (hybrid), the same bits as the serial fluid too
foreach(run 1 2 3 4 2t)
  string(REPLACE "t" "" ranks ${run})
  set(threads 1)
  if(run MATCHES "t$")
    set(threads 2)
  endif()
  add_test(NAME unit_mpi_${run}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe ${MPIEXEC_PREFLAGS}
            $<TARGET_FILE:unit_mpi> ${MPIEXEC_POSTFLAGS})
  # Open MPI refuses root without the two variables (CI runs as root); one thread per rank.
  set_tests_properties(unit_mpi_${run} PROPERTIES LABELS "unit;mpi" TIMEOUT 120 PROCESSORS ${ranks}
    ENVIRONMENT "OMP_NUM_THREADS=${threads};OMP_WAIT_POLICY=passive;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endforeach()
