# A downstream project, as a user would write it.
cmake_minimum_required(VERSION 3.20)
project(mrfluid_consumer LANGUAGES CXX)

set(host_flags "${CMAKE_CXX_FLAGS_RELEASE}")
set(host_build_type "${CMAKE_BUILD_TYPE}")
if(MRFLUID_CONSUMER_MODE STREQUAL "add_subdirectory")
  add_subdirectory(${MRFLUID_SOURCE_DIR} mrfluid)
else()
  find_package(mrfluid 0.1 CONFIG REQUIRED)
endif()
# mrfluid must leave the host's flags and build type as they were
if(NOT CMAKE_CXX_FLAGS_RELEASE STREQUAL host_flags OR NOT CMAKE_BUILD_TYPE STREQUAL host_build_type)
  message(FATAL_ERROR "mrfluid changed the host's CMAKE_CXX_FLAGS_RELEASE ('${host_flags}' -> "
                      "'${CMAKE_CXX_FLAGS_RELEASE}') or CMAKE_BUILD_TYPE ('${host_build_type}' -> "
                      "'${CMAKE_BUILD_TYPE}')")
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mrfluid::mrfluid)
# The threads the library was built with reach the consumer through the target (main.cpp checks).
if(MRFLUID_CONSUMER_EXPECT_THREADS)
  target_compile_definitions(consumer PRIVATE MRFLUID_CONSUMER_EXPECT_THREADS=1)
endif()

# The options the installation was built with reach the consumer (find_package), and the scene
# target (JSON scene files, command lines) works downstream when it was built.
if(MRFLUID_CONSUMER_MODE STREQUAL "find_package")
  if(NOT DEFINED mrfluid_SCENE_FILES OR NOT DEFINED mrfluid_OPENMP OR NOT mrfluid_VERSION VERSION_GREATER_EQUAL 0.1)
    message(FATAL_ERROR "find_package(mrfluid) did not expose mrfluid_SCENE_FILES, mrfluid_OPENMP or mrfluid_VERSION")
  endif()
endif()
if(TARGET mrfluid::scene)
  add_executable(consumer_scene scene.cpp)
  target_link_libraries(consumer_scene PRIVATE mrfluid::scene)
endif()
