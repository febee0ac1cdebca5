#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/fuzz_*.cpp) with clang++-14 and ASan + UBSan and runs
# each for SECONDS (default 60) on a copy of its seed corpus (tests/fuzz/corpus/<loader>/, which
# stays unchanged; make_corpus regenerates it when a folder is missing or empty). Prints what
# libFuzzer reports (executions, coverage, corpus) and exits non-zero when a target crashed,
# leaked or reported a finding; the crash input is kept and its path printed.
#   scripts/run-fuzzers.sh [SECONDS]     e.g. scripts/run-fuzzers.sh 3600 for a long campaign
# Environment: MRFLUID_FUZZ_DIR (build and work folder, default build-fuzzers),
# CXX_FUZZ (default clang++-14), MRFLUID_FUZZ_JOBS (parallel libFuzzer jobs per target, default 1).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cxx=${CXX_FUZZ:-clang++-14}
work=${MRFLUID_FUZZ_DIR:-build-fuzzers}
jobs=${MRFLUID_FUZZ_JOBS:-1}
flags=(-std=c++20 -O1 -g -Iinclude -isystem /usr/include/eigen3)
sanitize=(-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
targets=(checkpoint two_sphere_table scene_file)
parallel=()
if [ "$jobs" -gt 1 ]; then parallel=(-jobs="$jobs" -workers="$jobs"); fi
mkdir -p "$work/tmp"
work=$(cd "$work" && pwd)
export TMPDIR="$work/tmp"  # the targets write each input to a temporary file there

for t in "${targets[@]}"; do
  if [ -z "$(ls -A "tests/fuzz/corpus/$t" 2>/dev/null)" ]; then
    echo "fuzz: seed corpus tests/fuzz/corpus/$t missing: generating it (tests/fuzz/make_corpus.cpp)"
    "$cxx" "${flags[@]}" tests/fuzz/make_corpus.cpp -o "$work/make_corpus"
    "$work/make_corpus" tests/fuzz/corpus
  fi
done

status=0
for t in "${targets[@]}"; do
  echo "fuzz: building fuzz_$t"
  "$cxx" "${flags[@]}" "${sanitize[@]}" "tests/fuzz/fuzz_$t.cpp" -o "$work/fuzz_$t"
  corpus="$work/corpus_$t"
  crashes="$work/crashes_$t"
  rm -rf "$corpus"
  mkdir -p "$corpus" "$crashes"
  cp "tests/fuzz/corpus/$t"/* "$corpus"/
  before=$(ls "$corpus" | wc -l)
  log="$work/fuzz_$t.log"
  echo "fuzz: running fuzz_$t for $seconds s on a copy of tests/fuzz/corpus/$t ($before files)"
  rc=0
  # run in the work folder: with -jobs, libFuzzer writes fuzz-N.log into the current folder
  (cd "$work" && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$work/fuzz_$t" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$crashes/" \
    "${parallel[@]}" "$corpus") >"$log" 2>&1 || rc=$?
  # the inputs that seeded the run, the last status line and the final stats
  grep -E '^#[0-9]+[[:space:]]+INITED' "$log" | tail -n 1 || true
  grep -E '^#[0-9]+[[:space:]]+(DONE|pulse|NEW|REDUCE)' "$log" | tail -n 1 || true
  grep -E '^stat::' "$log" || true
  after=$(ls "$corpus" | wc -l)
  echo "fuzz: fuzz_$t: exit $rc, corpus $before -> $after files (log $log)"
  if [ "$rc" -ne 0 ]; then
    status=1
    grep -E 'ERROR|SUMMARY|fuzz_[a-z_]+:|deadly signal|uncaught' "$log" | head -n 20 || true
    for f in "$crashes"/*; do
      [ -e "$f" ] && echo "fuzz: fuzz_$t: crash input kept at $f"
    done
  fi
done
exit $status
