#!/usr/bin/env bash
# Installs the Debian 12 packages mrfluid's build, tests, benchmarks and plots need, when missing.
# Safe to run again: it does nothing when everything is there. Needs root (or sudo) to install.
set -euo pipefail

packages=(cmake g++ make libeigen3-dev doctest-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev
  python3-matplotlib python3-vtk9 libopenmpi-dev openmpi-bin)
# The static checks (scripts/lint.sh, run by CI) need these too.
if [ "${MRFLUID_LINT:-0}" = 1 ]; then packages+=(clang-format clang-tidy cppcheck); fi
# The libFuzzer targets (scripts/run-fuzzers.sh, run by CI) need clang and its fuzzer runtime.
if [ "${MRFLUID_FUZZ:-0}" = 1 ]; then packages+=(clang libclang-rt-14-dev); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "mrfluid setup: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
