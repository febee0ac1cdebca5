#!/usr/bin/env bash
# Builds the library's main example (Release) and runs it: a small MR shear cell (chains of iron
# spheres between plates, resolved fluid, the planner's plan) that prints the plan, progress and
# the plate's shear stress in Pa against the carrier fluid's, and writes its outputs (CSV, VTK,
# shear_cell.png) into output/mr_shear_cell. The Newtonian channel (sheared_channel) is the
# smaller example: cmake --build build --target sheared_channel && build/examples/sheared_channel --out output
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs" --target mr_shear_cell
./build/examples/mr_shear_cell --scene examples/mr_shear_cell/mr_shear_cell.json "$@"
