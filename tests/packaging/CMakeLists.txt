# Packaging tests: a real downstream project uses mrfluid by find_package (installed into a
# temporary prefix) and by add_subdirectory, then runs. This is the include-and-instantiate use.
set(consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
set(work ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME packaging_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCONSUMER_DIR=${consumer}
    -DWORK_DIR=${work}/find_package -DMODE=find_package -DEXPECT_SCENE=${MRFLUID_SCENE_FILES} -DEXPECT_THREADS=${MRFLUID_OPENMP_FOUND} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
add_test(NAME packaging_add_subdirectory
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCONSUMER_DIR=${consumer}
    -DWORK_DIR=${work}/add_subdirectory -DMODE=add_subdirectory -DEXPECT_SCENE=${MRFLUID_SCENE_FILES} -DEXPECT_THREADS=${MRFLUID_OPENMP_FOUND} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
# COST (seconds): started first on a fresh build, beside the other long tests (tests/CMakeLists.txt)
set_tests_properties(packaging_find_package packaging_add_subdirectory PROPERTIES LABELS packaging TIMEOUT 600
  COST 28)
