# Script mode: install mrfluid into a temporary prefix (find_package mode) or point the consumer at
# the source tree (add_subdirectory mode), configure and build the consumer, then run it.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGV}")
  endif()
endfunction()

if(MODE STREQUAL "find_package")
  run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
  set(args -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DMRFLUID_CONSUMER_MODE=find_package)
else()
  set(args -DMRFLUID_SOURCE_DIR=${SOURCE_DIR} -DMRFLUID_CONSUMER_MODE=add_subdirectory)
endif()
# the host's own Release flags (the macro is checked by main.cpp): mrfluid must keep them. -O1, not
# CMake's -O3: the consumer runs for milliseconds, and its compile is most of this test's time.
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG -DMRFLUID_CONSUMER_HOST_FLAGS"
    -DMRFLUID_CONSUMER_EXPECT_THREADS=${EXPECT_THREADS} ${args})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
if(EXPECT_SCENE)  # mrfluid was built with MRFLUID_SCENE_FILES: the consumer must have found it
  run(${WORK_DIR}/build/consumer_scene)
endif()
