#!/usr/bin/env bash
# Builds the library's examples (Release) and runs the main one: a sheared channel (Couette flow)
# that prints the measured wall shear stress against the analytic value and writes a VTK file.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs" --target sheared_channel
mkdir -p output
./build/examples/sheared_channel output
