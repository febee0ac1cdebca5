#!/usr/bin/env bash
# Static checks: the folder-level include graph has no cycle (scripts/check-layout.sh),
# clang-format (no diff), cppcheck and clang-tidy over the library headers.
# The headers are checked through a translation unit that includes the umbrella header, one
# that includes the scene-file headers (target mrfluid::scene, not in the umbrella: they need
# nlohmann/json and CLI11), and one for the MPI headers (target mrfluid::mpi) when Open MPI is there.
set -euo pipefail
cd "$(dirname "$0")/.."
status=0

echo "lint: folder-level include graph (scripts/check-layout.sh)"
scripts/check-layout.sh || status=1

mapfile -t files < <(git ls-files 'include/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 'bench/*.cpp' 'bench/*.hpp' 'examples/*.cpp')
echo "lint: clang-format on ${#files[@]} files"
clang-format --dry-run --Werror "${files[@]}" || status=1

tu=$(mktemp --suffix=.cpp)
trap 'rm -f "$tu"' EXIT
echo '#include <mrfluid/mrfluid.hpp>' > "$tu"
echo 'int main() { return 0; }' >> "$tu"
scene_tu=$(mktemp --suffix=.cpp)
trap 'rm -f "$tu" "$scene_tu"' EXIT
echo '#include <mrfluid/plan/scene_command_line.hpp>' > "$scene_tu"
echo 'int main() { return 0; }' >> "$scene_tu"

mpi_tu=$(mktemp --suffix=.cpp)
trap 'rm -f "$tu" "$scene_tu" "$mpi_tu"' EXIT
tus=("$tu" "$scene_tu")
mpi_flags=()
if command -v mpicxx > /dev/null; then
  echo '#include <mrfluid/mpi/distributed_fluid.hpp>' > "$mpi_tu"
  echo '#include <mrfluid/mpi/distributed_dem.hpp>' >> "$mpi_tu"
  echo '#include <mrfluid/dem/contact/hertz.hpp>' >> "$mpi_tu"
  echo 'template class mrfluid::distributed_dem<2, mrfluid::hertz<>>;' >> "$mpi_tu"
  echo '#include <mrfluid/lattice/D2Q9.hpp>' >> "$mpi_tu"
  echo '#include <mrfluid/mpi/distributed_coupled_stepper.hpp>' >> "$mpi_tu"
  echo 'template class mrfluid::distributed_coupled_stepper<mrfluid::D2Q9, mrfluid::psm<>, mrfluid::hertz<>>;' >> "$mpi_tu"
  echo 'int main() { return 0; }' >> "$mpi_tu"
  tus+=("$mpi_tu")
  for dir in $(mpicxx --showme:incdirs); do mpi_flags+=(-isystem "$dir"); done
fi

echo "lint: cppcheck"
cppcheck --quiet --error-exitcode=1 --std=c++20 --language=c++ --enable=warning,performance,portability \
  --inline-suppr --suppress=missingIncludeSystem -I include "${tus[@]}" || status=1

echo "lint: clang-tidy"
clang-tidy --quiet "${tus[@]}" -- -std=c++20 -Iinclude -isystem /usr/include/eigen3 "${mpi_flags[@]}" || status=1

exit $status
