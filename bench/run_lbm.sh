#!/usr/bin/env bash
# Reproduces the "Lattice Boltzmann fluid" table of docs/performance.md: builds mrfluid_bench_lbm
# (Release, -march=native) in build-bench/, runs every case with 5 repetitions, prints the load and
# the table of medians. Extra arguments go to the benchmark (e.g. --benchmark_filter=D2Q9).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build-bench}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON > /dev/null
cmake --build "$build" --target mrfluid_bench_lbm -j"$(nproc)"
revision=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
git diff --quiet HEAD -- include/mrfluid/lbm include/mrfluid/lattice bench/lbm.cpp bench/reference_lbm.hpp bench/roofline.hpp 2>/dev/null || revision="$revision+uncommitted"
out=${OUT:-$build/lbm.json}
echo "load before: $(uptime)"
"$build/bench/mrfluid_bench_lbm" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_min_time=0.3 --benchmark_out="$out" --benchmark_out_format=json \
  --benchmark_context=mrfluid_revision="$revision" "$@"
echo "load after:  $(uptime)"
python3 bench/lbm_table.py "$out"
