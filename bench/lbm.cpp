// Fluid update throughput: the library's lattice_fluid (1 and 2 threads, the last argument; wall
// time) and hand-written single-threaded reference kernels, against the memory-bandwidth roofline
// (bench/roofline.hpp, one core).
//
// Counters: MLUPS         million lattice-node updates per second;
//           roofline_pct  MLUPS as a percentage of B_Q / (2 Q sizeof(Real)), B_Q the bandwidth of
//                         the kernel's own traffic without its arithmetic (Q arrays, the case's
//                         footprint, in place or two-lattice: bench/roofline.hpp), measured in
//                         this process before the case allocates its lattice;
//           roofline1_pct the same against the single-array STREAM bandwidth (best of a copy and
//                         an in-place update, measured at start-up): the older, lower ceiling;
//           stream_GBps   B_Q itself.
// Grids: 475x201 (the seed's shear lattice), 2048x2048 (D2Q9), 128^3 (D3Q19); periodic, BGK, and
// the library with TRT (mrfluid::trt, Lambda = 3/16: the *_trt cases) beside each BGK library case;
// the AA cases also far beyond the last-level cache, D2Q9 8192x8192 and D3Q19 256^3 (2.3-4.5 GiB).
//
// Reproduce (docs/performance.md):
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON
//   cmake --build build-bench --target mrfluid_bench_lbm
//   ./build-bench/bench/mrfluid_bench_lbm --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/streaming.hpp>
#include <mrfluid/lbm/trt.hpp>

#include "reference_lbm.hpp"
#include "roofline.hpp"
#include "threads.hpp"

namespace {

namespace ref = mrfluid::bench::reference;
using mrfluid::bench::lbm_bytes_per_node;
using mrfluid::bench::process_bandwidth;

constexpr double tau = 0.8;

using mrfluid::bench::lattice_traffic;

/// The Q-stream bandwidth of a case's footprint (call before allocating the case's lattice).
template <int Q, class Real>
double stream_of(lattice_traffic traffic, std::size_t nodes) {
  return mrfluid::bench::lattice_stream_bandwidth<Q, Real>(traffic, nodes);
}

/// Sets MLUPS, roofline_pct (against the Q-stream bandwidth `stream`), roofline1_pct (against the
/// single-array bandwidth) and stream_GBps from `updates` node updates done over the timed loop.
void set_counters(benchmark::State& state, double updates, double bytes_per_node, double stream) {
  using benchmark::Counter;
  state.counters["MLUPS"] = Counter(updates * 1e-6, Counter::kIsRate);
  state.counters["roofline_pct"] = Counter(updates * 100.0 * bytes_per_node / stream, Counter::kIsRate);
  state.counters["roofline1_pct"] =
      Counter(updates * 100.0 / process_bandwidth().limit(bytes_per_node), Counter::kIsRate);
  state.counters["stream_GBps"] = stream * 1e-9;
}

template <class Real>
ref::d2q9_populations<Real> reference_initial(std::size_t nx, std::size_t ny) {
  auto p = ref::d2q9_populations<Real>::padded_like_library(nx, ny);
  p.set_equilibrium([&](std::size_t x, std::size_t y) {
    const double kx = 6.283185307179586 / double(nx), ky = 6.283185307179586 / double(ny);
    return std::tuple{1.0, 0.05 * std::sin(ky * double(y)), 0.05 * std::sin(kx * double(x))};
  });
  return p;
}

// ---- the bandwidth itself, as benchmarks: their medians show how much it moves over a run (the
// counters of the LBM benchmarks use the value measured once at start-up).
void BM_bandwidth_copy(benchmark::State& state) {
  const std::size_t bytes = mrfluid::bench::default_stream_bytes();
  double best = 0.0;
  for (auto _ : state) best = std::max(best, mrfluid::bench::measure_copy(1, bytes));
  state.counters["GBps"] = best * 1e-9;
}
void BM_bandwidth_update(benchmark::State& state) {
  const std::size_t bytes = mrfluid::bench::default_stream_bytes();
  double best = 0.0;
  for (auto _ : state) best = std::max(best, mrfluid::bench::measure_update(1, bytes));
  state.counters["GBps"] = best * 1e-9;
}

// ---- hand-written reference: D2Q9 BGK periodic, two-lattice pull
template <class Real>
void BM_reference_D2Q9_pull(benchmark::State& state) {
  const auto nx = static_cast<std::size_t>(state.range(0)), ny = static_cast<std::size_t>(state.range(1));
  const double stream = stream_of<9, Real>(lattice_traffic::two_lattice, nx * ny);
  auto a = reference_initial<Real>(nx, ny);
  auto b = a;
  const Real omega = Real(1) / Real(tau);
  for (auto _ : state) {
    ref::d2q9_bgk_pull(a, b, omega);
    std::swap(a, b);
    benchmark::ClobberMemory();
  }
  set_counters(state, double(state.iterations()) * double(nx * ny), lbm_bytes_per_node<Real>(9), stream);
}

// ---- hand-written reference: D2Q9 BGK periodic, AA pattern (one iteration = an even and an odd step)
template <class Real>
void BM_reference_D2Q9_aa(benchmark::State& state) {
  const auto nx = static_cast<std::size_t>(state.range(0)), ny = static_cast<std::size_t>(state.range(1));
  const double stream = stream_of<9, Real>(lattice_traffic::in_place, nx * ny);
  auto a = reference_initial<Real>(nx, ny);
  const Real omega = Real(1) / Real(tau);
  for (auto _ : state) {
    ref::d2q9_bgk_aa_even(a, omega);
    ref::d2q9_bgk_aa_odd(a, omega);
    benchmark::ClobberMemory();
  }
  set_counters(state, 2.0 * double(state.iterations()) * double(nx * ny), lbm_bytes_per_node<Real>(9),
               stream);
}

// ---- hand-written reference: D3Q19 BGK periodic, both schemes (AA: an even and an odd step per iteration)
template <class Real, bool AA>
void BM_reference_D3Q19(benchmark::State& state) {
  const auto nx = static_cast<std::size_t>(state.range(0)), ny = static_cast<std::size_t>(state.range(1)),
             nz = static_cast<std::size_t>(state.range(2));
  const double stream =
      stream_of<19, Real>(AA ? lattice_traffic::in_place : lattice_traffic::two_lattice, nx * ny * nz);
  ref::d3q19_populations<Real> a(nx, ny, nz);
  const double kx = 6.283185307179586 / double(nx), ky = 6.283185307179586 / double(ny);
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x)
        for (int i = 0; i < 19; ++i)
          a(i, x, y, z) =
              ref::d3q19_populations<Real>::equilibrium(i, Real(1), Real(0.05 * std::sin(ky * double(y))),
                                                        Real(0.05 * std::sin(kx * double(x))), Real(0));
  // one lattice only for AA
  auto b = AA ? ref::d3q19_populations<Real>(1, 1, 1) : a;
  const Real omega = Real(1) / Real(tau);
  for (auto _ : state) {
    if constexpr (AA) {
      ref::d3q19_bgk_aa_even(a, omega);
      ref::d3q19_bgk_aa_odd(a, omega);
    } else {
      ref::d3q19_bgk_pull(a, b, omega);
      ref::d3q19_bgk_pull(b, a, omega);
    }
    benchmark::ClobberMemory();
  }
  set_counters(state, 2.0 * double(state.iterations()) * double(nx * ny * nz), lbm_bytes_per_node<Real>(19),
               stream);
}

// ---- the library: mrfluid::lattice_fluid<L, Collision, Real, Streaming>, periodic, no body force.
// The density check is switched off (check_interval = 0) so that the kernel alone is timed; with
// the default (every 100 steps) it adds one read of the populations per 100 steps (~1 %).
template <class L, class Real, class Streaming, class Collision = mrfluid::bgk>
void BM_library(benchmark::State& state) {
  using fluid_t = mrfluid::lattice_fluid<L, Collision, Real, Streaming>;
  const auto threads = mrfluid::bench::threads_of(state, int(fluid_t::D));
  typename fluid_t::params p;
  std::size_t nodes = 1;
  for (std::size_t a = 0; a < fluid_t::D; ++a) {
    p.extent[a] = static_cast<std::size_t>(state.range(static_cast<int>(a)));
    nodes *= p.extent[a];
  }
  const double stream = stream_of<int(L::q), Real>(
      fluid_t::in_place ? lattice_traffic::in_place : lattice_traffic::two_lattice, nodes);
  p.tau = Real(tau);
  p.check_interval = 0;
  fluid_t fluid(p);
  const double kx = 6.283185307179586 / double(p.extent[0]), ky = 6.283185307179586 / double(p.extent[1]);
  fluid.initialize([&](const typename fluid_t::coordinates& c) {
    typename fluid_t::state s{Real(1), {}};
    s.u[0] = Real(0.05 * std::sin(ky * double(c[1])));
    s.u[1] = Real(0.05 * std::sin(kx * double(c[0])));
    return s;
  });
  for (auto _ : state) {
    fluid.step();  // two steps per iteration: an AA pair (local + streaming sweep)
    fluid.step();
    benchmark::ClobberMemory();
  }
  set_counters(state, 2.0 * double(state.iterations()) * double(nodes), lbm_bytes_per_node<Real>(L::q),
               stream);
}

/// Registers every case, library and reference side by side so that each ratio is taken from
/// neighbouring measurements: D2Q9 on 475x201 and 2048x2048, D3Q19 on 128^3; double and float;
/// two-lattice pull and AA pattern.
template <class Real>
void register_cases(const char* real) {
  const std::string r = std::string("<") + real + ">";
  // the hand-written references run on one thread, the library with 1 and 2 (last argument)
  const auto add = [&](const std::string& name, auto fn, std::vector<std::int64_t> args) {
    auto* b = benchmark::RegisterBenchmark((name + r).c_str(), fn)->Unit(benchmark::kMillisecond);
    if (name.find("library") != std::string::npos) {
      mrfluid::bench::per_thread_count(b, args);
    } else {
      b->Args(args);
    }
  };
  for (const auto& [nx, ny] : {std::pair<std::int64_t, std::int64_t>{475, 201}, {2048, 2048}}) {
    add("D2Q9_pull_reference", BM_reference_D2Q9_pull<Real>, {nx, ny});
    add("D2Q9_pull_library", BM_library<mrfluid::D2Q9, Real, mrfluid::two_lattice>, {nx, ny});
    add("D2Q9_pull_library_trt", BM_library<mrfluid::D2Q9, Real, mrfluid::two_lattice, mrfluid::trt>,
        {nx, ny});
    add("D2Q9_aa_reference", BM_reference_D2Q9_aa<Real>, {nx, ny});
    add("D2Q9_aa_library", BM_library<mrfluid::D2Q9, Real, mrfluid::aa_pattern>, {nx, ny});
    add("D2Q9_aa_library_trt", BM_library<mrfluid::D2Q9, Real, mrfluid::aa_pattern, mrfluid::trt>, {nx, ny});
  }
  add("D3Q19_pull_reference", BM_reference_D3Q19<Real, false>, {128, 128, 128});
  add("D3Q19_pull_library", BM_library<mrfluid::D3Q19, Real, mrfluid::two_lattice>, {128, 128, 128});
  add("D3Q19_pull_library_trt", BM_library<mrfluid::D3Q19, Real, mrfluid::two_lattice, mrfluid::trt>,
      {128, 128, 128});
  add("D3Q19_aa_reference", BM_reference_D3Q19<Real, true>, {128, 128, 128});
  add("D3Q19_aa_library", BM_library<mrfluid::D3Q19, Real, mrfluid::aa_pattern>, {128, 128, 128});
  add("D3Q19_aa_library_trt", BM_library<mrfluid::D3Q19, Real, mrfluid::aa_pattern, mrfluid::trt>,
      {128, 128, 128});
  // far beyond the last-level cache: the AA pattern only (one lattice; a second would double the
  // 2.3-4.5 GiB footprints), the case and its Q-stream probe one after the other
  add("D2Q9_aa_reference", BM_reference_D2Q9_aa<Real>, {8192, 8192});
  add("D2Q9_aa_library", BM_library<mrfluid::D2Q9, Real, mrfluid::aa_pattern>, {8192, 8192});
  add("D3Q19_aa_reference", BM_reference_D3Q19<Real, true>, {256, 256, 256});
  add("D3Q19_aa_library", BM_library<mrfluid::D3Q19, Real, mrfluid::aa_pattern>, {256, 256, 256});
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("bandwidth_copy", BM_bandwidth_copy)->Iterations(3);
  benchmark::RegisterBenchmark("bandwidth_update", BM_bandwidth_update)->Iterations(3);
  register_cases<double>("double");
  register_cases<float>("float");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const auto& b = process_bandwidth();
  benchmark::AddCustomContext("bandwidth_copy_GBps", std::to_string(b.copy * 1e-9));
  benchmark::AddCustomContext("bandwidth_update_GBps", std::to_string(b.update * 1e-9));
  benchmark::AddCustomContext("bandwidth_best_GBps", std::to_string(b.best() * 1e-9));
  benchmark::AddCustomContext("bandwidth_array_MiB", std::to_string(b.array_bytes >> 20));
  benchmark::AddCustomContext("roofline_D2Q9_double_MLUPS",
                              std::to_string(b.limit(lbm_bytes_per_node<double>(9)) * 1e-6));
  benchmark::AddCustomContext("roofline_D3Q19_double_MLUPS",
                              std::to_string(b.limit(lbm_bytes_per_node<double>(19)) * 1e-6));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
