#!/usr/bin/env bash
# The seed's shear-rheology sweep (8 shear rates x 3 fields, mutual dipoles) in one command, two
# cases at a time on two cores, resumable (finished cases are kept): builds examples/mr_shear_cell
# natively, runs scripts/shear_sweep.py on seed_rheology.json (the cases in OUT/cases), then writes
# the results table into docs/ (seed_sweep_couette.md and .csv, which docs/rheology.md discusses)
# and the charts into docs/images/ (seed_sweep_couette_stress.png, _mason.png). About 35 min on a
# 2-core machine (docs/rheology.md).
#   examples/shear_rheology/run.sh [OUT]        (default OUT: output/shear_rheology)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-output/shear_rheology}
scripts/setup-debian.sh
cmake -S . -B build-native -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON -DMRFLUID_BUILD_TESTS=OFF
cmake --build build-native -j "$(nproc 2>/dev/null || echo 2)" --target mr_shear_cell
scripts/shear_sweep.py run --binary build-native/examples/mr_shear_cell \
  --scene examples/shear_rheology/seed_rheology.json --jobs 2 --out "$out/cases"
scripts/shear_sweep.py report --out "$out/cases" --markdown docs/seed_sweep_couette.md --charts docs/images
