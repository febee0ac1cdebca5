// The fluid scene of bench/palabos_lbm.py, mrfluid's side (bench/palabos/palabos_d2q9.cpp is
// Palabos'): BGK (double) on a fully periodic N x N lattice (N^3 with --d3q19), tau = 0.8, started at
// equilibrium with rho = 1, u_x = 0.05 sin(2 pi y / N), u_y = 0.05 sin(2 pi x / N) (u_z = 0), as
// bench/lbm.cpp's BM_library; one thread.
//
//   mrfluid_peer_fluid_periodic N WARMUP STEPS FINAL.txt [--aa] [--d3q19]
//
// mrfluid::lattice_fluid<D2Q9 (or D3Q19), bgk, double, two_lattice (or aa_pattern with --aa)>, the
// density check off (check_interval = 0) so that the kernel alone is timed, as in BM_library. Runs
// WARMUP steps, then times STEPS steps; prints "MLUPS <value>" and writes the final velocity of every
// node, "ux uy" ("ux uy uz"), 17 digits, x fastest: node x + N (y + N z) on that line. The velocity
// is read through lattice_fluid::macroscopic(), which gathers the incoming populations for either
// parity of the AA pattern, so STEPS may be odd.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include <mrfluid/core/parallel.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/streaming.hpp>

namespace {

/// An integer argument >= min, or an error naming it and its value.
long parse_count(const char* name, const char* text, long min) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < min)
    throw std::invalid_argument(std::string(name) + " = '" + text +
                                "': must be an integer >= " + std::to_string(min));
  return v;
}

template <class L, class Streaming>
void run(std::size_t n, long warmup, long steps, const char* final_path) {
  using fluid_t = mrfluid::lattice_fluid<L, mrfluid::bgk, double, Streaming>;
  typename fluid_t::params p;
  p.extent.fill(n);
  p.tau = 0.8;
  p.check_interval = 0;
  fluid_t fluid(p);
  const double k = 6.283185307179586 / double(n);
  fluid.initialize([&](const typename fluid_t::coordinates& c) {
    typename fluid_t::state s{1.0, {}};
    s.u[0] = 0.05 * std::sin(k * double(c[1]));
    s.u[1] = 0.05 * std::sin(k * double(c[0]));
    return s;
  });
  for (long s = 0; s < warmup; ++s) fluid.step();
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) fluid.step();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  typename fluid_t::field m;
  fluid.macroscopic(m);
  std::ofstream out(final_path);
  if (!out) throw std::runtime_error(std::string("cannot write ") + final_path);
  out.precision(17);
  for (std::size_t i = 0; i < fluid.node_count(); ++i) {
    for (std::size_t a = 0; a < fluid_t::D; ++a) out << (a ? " " : "") << m.u[a][i];
    out << '\n';
  }
  std::printf("MLUPS %.6g\n", double(fluid.node_count()) * double(steps) / seconds * 1e-6);
}

}  // namespace

int main(int argc, char** argv) {
  bool aa = false, d3q19 = false;
  int positional = 0;
  const char* args[4] = {};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--aa") == 0) {
      aa = true;
    } else if (std::strcmp(argv[i], "--d3q19") == 0) {
      d3q19 = true;
    } else if (positional < 4 && std::strncmp(argv[i], "--", 2) != 0) {
      args[positional++] = argv[i];
    } else {
      positional = -1;
      break;
    }
  }
  if (positional != 4) {
    std::fprintf(stderr, "usage: %s N WARMUP STEPS FINAL.txt [--aa] [--d3q19]\n", argv[0]);
    return 2;
  }
  try {
    const auto n = static_cast<std::size_t>(parse_count("N", args[0], 1));
    const long warmup = parse_count("WARMUP", args[1], 0), steps = parse_count("STEPS", args[2], 1);
    const mrfluid::thread_count_scope one_thread(1);
    if (d3q19) {
      aa ? run<mrfluid::D3Q19, mrfluid::aa_pattern>(n, warmup, steps, args[3])
         : run<mrfluid::D3Q19, mrfluid::two_lattice>(n, warmup, steps, args[3]);
    } else {
      aa ? run<mrfluid::D2Q9, mrfluid::aa_pattern>(n, warmup, steps, args[3])
         : run<mrfluid::D2Q9, mrfluid::two_lattice>(n, warmup, steps, args[3]);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mrfluid_peer_fluid_periodic: %s\n", e.what());
    return 1;
  }
}
