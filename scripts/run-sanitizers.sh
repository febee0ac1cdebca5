#!/usr/bin/env bash
# Builds the unit tests with AddressSanitizer + UndefinedBehaviorSanitizer and runs them.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DMRFLUID_SANITIZE=ON \
  -DMRFLUID_BUILD_BENCHMARKS=OFF -DMRFLUID_BUILD_EXAMPLES=OFF -DMRFLUID_BUILD_VALIDATION=OFF \
  -DMRFLUID_MPI=ON
cmake --build build-asan -j "$jobs"  # failtests are built by ctest itself, and not run here
# the tests' scratch files in a folder of this run's own: two checkouts testing at once do not collide
TMPDIR=$(mktemp -d) && export TMPDIR && trap 'rm -rf "$TMPDIR"' EXIT
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit -LE mpi
# The MPI tests (label mpi, when Open MPI was found): Open MPI leaves its own allocations at
# MPI_Finalize. Its plugins stay loaded (disable_dlclose) and the leak stacks are unwound in full,
# so every frame is named and scripts/lsan-openmpi.supp drops the stacks that pass through Open
# MPI's libraries; a leak in mrfluid's own code is still reported.
if ctest --test-dir build-asan -N -L mpi | grep -q "Total Tests: [1-9]"; then
  OMPI_MCA_mca_base_component_disable_dlclose=1 ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 \
    LSAN_OPTIONS="suppressions=$PWD/scripts/lsan-openmpi.supp" UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure -L mpi
fi
