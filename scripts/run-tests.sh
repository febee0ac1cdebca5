#!/usr/bin/env bash
# Builds the test programs (Release) and runs the default test suite through ctest. The examples
# and benchmarks are built by `cmake --build build` (CI does it after this script).
# Long validations carry the ctest label "long" and are left out here (their programs too): run them with
#   cmake --build build --target mrfluid_long_tests && ctest --test-dir build -L long
# The "extended" validations (half a minute or more each; CI runs them after this script) likewise:
#   cmake --build build --target mrfluid_extended_tests && ctest --test-dir build -L extended
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMRFLUID_WERROR=ON
cmake --build build -j "$jobs" --target mrfluid_tests
# the tests' scratch files in a folder of this run's own: two checkouts testing at once do not collide
TMPDIR=$(mktemp -d) && export TMPDIR && trap 'rm -rf "$TMPDIR"' EXIT
ctest --test-dir build --output-on-failure -j "$jobs" -LE 'long|extended'
