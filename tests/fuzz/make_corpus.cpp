// Writes the fuzzers' seed corpus (scripts/run-fuzzers.sh builds and runs it when a corpus
// folder is missing or empty; the output is checked in under tests/fuzz/corpus/):
//   <dir>/checkpoint/       checkpoints of the fuzz scene (fuzz_scene.hpp): a fresh state, a
//                           stepped state (contact and magnetic pair), the same with AA streaming
//   <dir>/two_sphere_table/ the smallest tables build() allows (6 nodes; 8 nodes at another mu_r)
//   make_corpus <dir>
#include <cstdio>
#include <filesystem>
#include <string>

#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/magnetic/cutoff_tabulated.hpp>

#include "fuzz_scene.hpp"

namespace fs = std::filesystem;

namespace {
template <class Fluid>
void write_checkpoint(const fs::path& path, int fluid_steps, int dem_steps) {
  Fluid f(fuzz::fluid_params<Fluid>());
  f.run(static_cast<std::size_t>(fluid_steps));
  fuzz::sys_t s = fuzz::make_system();
  fuzz::magnetism_t m = fuzz::make_magnetism(s);
  for (int k = 0; k < dem_steps; ++k) {
    s.step(1e-3);
    m.update(s.particles(), s.box());
  }
  mrfluid::checkpoint_writer w;
  f.save(w, "fluid.");
  s.save(w, "dem.");
  m.save(w, "magnetism.");
  w.write(path);
  std::printf("%s (%ju bytes)\n", path.c_str(), static_cast<std::uintmax_t>(fs::file_size(path)));
}

void write_table(const fs::path& path, double mu_r, int nodes, double table_cutoff) {
  mrfluid::two_sphere_table_params tp;
  tp.nodes = nodes;
  tp.table_cutoff = table_cutoff;
  mrfluid::two_sphere_table::build(mu_r, tp).save(path.string());
  std::printf("%s (%ju bytes)\n", path.c_str(), static_cast<std::uintmax_t>(fs::file_size(path)));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_corpus <dir>\n");
    return 2;
  }
  const fs::path dir = argv[1];
  fs::create_directories(dir / "checkpoint");
  fs::create_directories(dir / "two_sphere_table");
  write_checkpoint<fuzz::fluid_t>(dir / "checkpoint" / "fresh.ckpt", 0, 0);
  write_checkpoint<fuzz::fluid_t>(dir / "checkpoint" / "stepped.ckpt", 3, 2);
  write_checkpoint<fuzz::fluid_aa_t>(dir / "checkpoint" / "stepped_aa.ckpt", 3, 2);
  write_table(dir / "two_sphere_table" / "mu5_nodes6.txt", 5.0, 6, 3.0);
  write_table(dir / "two_sphere_table" / "mu2_nodes8.txt", 2.0, 8, 4.0);
  return 0;
}
