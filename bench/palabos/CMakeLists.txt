# The Palabos side of bench/palabos_lbm.py: its own project, configured apart from mrfluid's build
# (the CI machine has no Palabos):
#   apt-get install libplb-dev libopenmpi-dev
#   cmake -S bench/palabos -B build-palabos -DCMAKE_BUILD_TYPE=Release && cmake --build build-palabos
cmake_minimum_required(VERSION 3.20)
project(mrfluid_palabos_peer LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The flags of mrfluid's portable Release build (CMake's GCC/Clang default; no -march=native).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "Release flags" FORCE)

# Debian's PalabosConfig.cmake is a find module in disguise: it sets PALABOS_INCLUDE_DIR and
# PALABOS_LIBRARIES (and finds Eigen3 and TinyXML, which the headers include).
find_package(Palabos CONFIG QUIET)
if(NOT PALABOS_INCLUDE_DIR OR NOT PALABOS_LIBRARIES)
  message(FATAL_ERROR "mrfluid_palabos_peer: Palabos not found (apt-get install libplb-dev)")
endif()
# Debian builds libplb with PLB_MPI_PARALLEL: the headers must see the same macro (class layouts
# and mpi.h), so the program links MPI too; it runs as one rank without mpirun.
find_package(MPI COMPONENTS CXX)
if(NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "mrfluid_palabos_peer: MPI not found: Debian's libplb needs mpi.h (apt-get install libopenmpi-dev)")
endif()

# palabos_d2q9 and palabos_d3q19: the 2D scene and its 3D twin.
foreach(name palabos_d2q9 palabos_d3q19)
  add_executable(${name} ${name}.cpp)
  target_compile_features(${name} PRIVATE cxx_std_11)
  target_compile_definitions(${name} PRIVATE PLB_MPI_PARALLEL)
  target_include_directories(${name} SYSTEM PRIVATE ${PALABOS_INCLUDE_DIR} ${TINYXML_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE ${PALABOS_LIBRARIES} ${TINYXML_LIBRARIES} MPI::MPI_CXX)
endforeach()
