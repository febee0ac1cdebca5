cmake_minimum_required(VERSION 3.20)
project(mrfluid VERSION 0.1.0 DESCRIPTION "Header-only LBM-DEM library for magnetorheological fluids" LANGUAGES CXX)

# Options default to ON only when mrfluid is the top-level project (nlohmann/json, fmt style).
set(MRFLUID_IS_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(MRFLUID_IS_TOP_LEVEL ON)
endif()

option(MRFLUID_BUILD_TESTS "Build the unit and validation tests" ${MRFLUID_IS_TOP_LEVEL})
option(MRFLUID_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${MRFLUID_IS_TOP_LEVEL})
option(MRFLUID_BUILD_EXAMPLES "Build the examples" ${MRFLUID_IS_TOP_LEVEL})
option(MRFLUID_INSTALL "Generate the install target" ${MRFLUID_IS_TOP_LEVEL})
option(MRFLUID_NATIVE "Compile benchmarks and examples with -march=native" OFF)
option(MRFLUID_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MRFLUID_WERROR "Treat warnings as errors in the project's own targets" OFF)
option(MRFLUID_OPENMP "Run the hot loops on all cores with OpenMP (the compiler's runtime), when found" ON)
option(MRFLUID_MPI "mrfluid::mpi: the fluid split over MPI ranks (Open MPI, libopenmpi-dev), when found" ON)
option(MRFLUID_SCENE_FILES "mrfluid::scene: JSON scene files and command lines (nlohmann-json3-dev, libcli11-dev)" ON)

# A good guest: the host's build type and flags are never touched when mrfluid is a subproject
# (CMake's own Release flags for GCC and Clang are already -O3 -DNDEBUG).
if(MRFLUID_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# ---- the library: header-only INTERFACE target --------------------------------------------
add_library(mrfluid INTERFACE)
add_library(mrfluid::mrfluid ALIAS mrfluid)
target_include_directories(mrfluid INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mrfluid INTERFACE cxx_std_20)
target_link_libraries(mrfluid INTERFACE Eigen3::Eigen)

# ---- threads (core/parallel.hpp): exported with the target, so a downstream project inherits them
set(MRFLUID_OPENMP_FOUND OFF)
if(MRFLUID_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    set(MRFLUID_OPENMP_FOUND ON)
    target_link_libraries(mrfluid INTERFACE OpenMP::OpenMP_CXX)
    target_compile_definitions(mrfluid INTERFACE MRFLUID_OPENMP=1)
  else()
    message(STATUS "mrfluid: OpenMP not found: the library runs on one thread")
  endif()
endif()
message(STATUS "mrfluid: threads (OpenMP): ${MRFLUID_OPENMP_FOUND}")

# ---- MPI (mpi/distributed_fluid.hpp): a separate target, so that mrfluid::mrfluid needs no MPI --
set(MRFLUID_MPI_FOUND OFF)
if(MRFLUID_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(MRFLUID_MPI_FOUND ON)
    add_library(mrfluid_mpi INTERFACE)
    add_library(mrfluid::mpi ALIAS mrfluid_mpi)
    set_target_properties(mrfluid_mpi PROPERTIES EXPORT_NAME mpi)
    target_link_libraries(mrfluid_mpi INTERFACE mrfluid MPI::MPI_CXX)
  else()
    message(STATUS "mrfluid: MPI not found: no mrfluid::mpi")
  endif()
endif()
message(STATUS "mrfluid: MPI: ${MRFLUID_MPI_FOUND}")

# ---- scene files and command lines (plan/scene_file.hpp, plan/scene_command_line.hpp) ------
# A separate target, so that a project that only includes the models needs neither package.
if(MRFLUID_SCENE_FILES)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 2 REQUIRED)
  add_library(mrfluid_scene INTERFACE)
  add_library(mrfluid::scene ALIAS mrfluid_scene)
  set_target_properties(mrfluid_scene PROPERTIES EXPORT_NAME scene)
  target_link_libraries(mrfluid_scene INTERFACE mrfluid nlohmann_json::nlohmann_json CLI11::CLI11)
elseif(MRFLUID_BUILD_EXAMPLES)
  message(FATAL_ERROR "mrfluid: the examples read scene files: MRFLUID_SCENE_FILES must be ON "
                      "(or MRFLUID_BUILD_EXAMPLES OFF)")
endif()

# ---- settings for the project's own programs (not exported) ---------------------------------
add_library(mrfluid_dev INTERFACE)
target_link_libraries(mrfluid_dev INTERFACE mrfluid::mrfluid $<TARGET_NAME_IF_EXISTS:mrfluid_scene>)
target_compile_options(mrfluid_dev INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  $<$<BOOL:${MRFLUID_WERROR}>:-Werror>)
if(MRFLUID_SANITIZE)
  target_compile_options(mrfluid_dev INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(mrfluid_dev INTERFACE -fsanitize=address,undefined)
endif()
add_library(mrfluid_native INTERFACE)
target_link_libraries(mrfluid_native INTERFACE mrfluid_dev)
if(MRFLUID_NATIVE)
  target_compile_options(mrfluid_native INTERFACE -march=native)
endif()

if(MRFLUID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MRFLUID_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(MRFLUID_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# ---- install and package config ------------------------------------------------------------
if(MRFLUID_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(mrfluid_exported mrfluid)
  if(MRFLUID_SCENE_FILES)
    list(APPEND mrfluid_exported mrfluid_scene)
  endif()
  if(MRFLUID_MPI_FOUND)
    list(APPEND mrfluid_exported mrfluid_mpi)
  endif()
  install(TARGETS ${mrfluid_exported} EXPORT mrfluidTargets)
  set(MRFLUID_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/mrfluid)
  install(EXPORT mrfluidTargets NAMESPACE mrfluid:: DESTINATION ${MRFLUID_CMAKE_DIR})
  export(EXPORT mrfluidTargets NAMESPACE mrfluid:: FILE ${CMAKE_CURRENT_BINARY_DIR}/mrfluidTargets.cmake)
  configure_package_config_file(cmake/mrfluidConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mrfluidConfig.cmake
    INSTALL_DESTINATION ${MRFLUID_CMAKE_DIR})
  # Header-only: the version file must not depend on the consumer's pointer size.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mrfluidConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mrfluidConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mrfluidConfigVersion.cmake
    DESTINATION ${MRFLUID_CMAKE_DIR})
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()
