# The Google Benchmark programs: built as part of mrfluid (MRFLUID_BUILD_BENCHMARKS), or on their
# own against an installed mrfluid:
#   cmake -S bench -B build-bench-only -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON \
#         -DCMAKE_PREFIX_PATH=<mrfluid install prefix>
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.20)
  project(mrfluid_bench LANGUAGES CXX)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "Release flags" FORCE)
  option(MRFLUID_NATIVE "Compile benchmarks with -march=native" OFF)
  find_package(mrfluid CONFIG REQUIRED)
  # The settings the in-tree build takes from mrfluid_dev / mrfluid_native.
  add_library(mrfluid_native INTERFACE)
  target_link_libraries(mrfluid_native INTERFACE mrfluid::mrfluid)
  target_compile_options(mrfluid_native INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    $<$<BOOL:${MRFLUID_NATIVE}>:-march=native>)
endif()

find_package(benchmark REQUIRED)

# Every bench/<module>.cpp is one Google Benchmark program: mrfluid_bench_<module>.
file(GLOB mrfluid_bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${mrfluid_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(mrfluid_bench_${name} ${src})
  target_link_libraries(mrfluid_bench_${name} PRIVATE mrfluid_native benchmark::benchmark)
  target_include_directories(mrfluid_bench_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

# Under MPI (bench/mpi/*.cpp, mpiexec -n N): mrfluid_bench_mpi_<name>, when mrfluid::mpi exists.
if(TARGET mrfluid_mpi OR TARGET mrfluid::mpi)
  file(GLOB mrfluid_bench_mpi_sources ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*.cpp)
  foreach(src ${mrfluid_bench_mpi_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(mrfluid_bench_mpi_${name} ${src})
    target_link_libraries(mrfluid_bench_mpi_${name} PRIVATE mrfluid_native mrfluid::mpi benchmark::benchmark)
  endforeach()
endif()

# Peer comparisons (bench/peers/*.cpp): plain programs that run a scene a peer code runs too, from
# the same start state (bench/lammps_friction.py drives them): mrfluid_peer_<name>.
file(GLOB mrfluid_peer_sources ${CMAKE_CURRENT_SOURCE_DIR}/peers/*.cpp)
foreach(src ${mrfluid_peer_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(mrfluid_peer_${name} ${src})
  target_link_libraries(mrfluid_peer_${name} PRIVATE mrfluid_native)
endforeach()

# Chart programs (bench/charts/*.cpp, driven by scripts/make-charts.sh): plain programs that measure
# speed against accuracy and the stability maps and write CSV: mrfluid_chart_<name>. In-tree only,
# since they share the validation tests' set-ups (tests/validation).
if(NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  file(GLOB mrfluid_chart_sources ${CMAKE_CURRENT_SOURCE_DIR}/charts/*.cpp)
  foreach(src ${mrfluid_chart_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(mrfluid_chart_${name} ${src})
    target_link_libraries(mrfluid_chart_${name} PRIVATE mrfluid_native)
    target_include_directories(mrfluid_chart_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/charts
                                                             ${PROJECT_SOURCE_DIR}/tests/validation ${PROJECT_SOURCE_DIR}/tests)
  endforeach()
endif()
