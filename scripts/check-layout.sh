#!/usr/bin/env bash
# Prints the folder-level include graph of include/mrfluid and exits 1 on a cycle
# (scripts/check-layout.py; known edges scheduled to go are in scripts/layout-allow.txt).
set -euo pipefail
exec python3 "$(dirname "$0")/check-layout.py" "$@"
