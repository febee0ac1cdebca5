#!/usr/bin/env bash
# Builds the unit tests with AddressSanitizer + UndefinedBehaviorSanitizer and runs them.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DMRFLUID_SANITIZE=ON \
  -DMRFLUID_BUILD_BENCHMARKS=OFF -DMRFLUID_BUILD_EXAMPLES=OFF -DMRFLUID_BUILD_VALIDATION=OFF \
  -DMRFLUID_MPI=OFF  # Open MPI's runtime is not instrumented: its tests run in the Release suite (docs/parallel.md)
cmake --build build-asan -j "$jobs"  # failtests are built by ctest itself, and not run here
# the tests' scratch files in a folder of this run's own: two checkouts testing at once do not collide
TMPDIR=$(mktemp -d) && export TMPDIR && trap 'rm -rf "$TMPDIR"' EXIT
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -L unit
