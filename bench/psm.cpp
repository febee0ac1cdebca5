// PSM update throughput: the fluid step with mrfluid::psm (particles covering ~10 % of the
// lattice) against the same lattice with mrfluid::bgk, single-threaded, and the cost of rebuilding
// the coverage map and summing the per-particle loads each step; each with BGK and with TRT
// (mrfluid::trt, Lambda = 3/16) as the fluid collision (psm<bgk> vs psm<trt>: the TRT variants).
//
// Counters: MLUPS        million lattice-node updates per second (every node, fluid or covered);
//           roofline_pct MLUPS as a percentage of B / (2 Q sizeof(Real)), B the bandwidth measured
//                        in this process at start-up (bench/roofline.hpp). PSM also reads the
//                        coverage map's runs (per row), the heads and entries of the covered nodes;
//                        they are not counted.
//           particles    number of particles.
// Cases: 475x201 with 341 particles of R = 3 (the seed's 10 % shear case: walls on y, the top one
// moving) and 2048x2048 with 14 836 particles of R = 3 (periodic, also 10 %), particles on a jittered
// square lattice.
//   step        the fluid step alone (coverage built once, particles fixed)
//   no_particles the psm policy with an empty map (no covered run: every row is one vectorised
//               fluid run, so this should match D2Q9_bgk / D2Q9_trt)
//   coupled     coverage rebuilt from moving particles + fluid step + load sums (one fluid step of a
//               coupled run, without the DEM part)
// lattice_fluid::step(coverage) splits each row at the map's covered runs (the covered-runs hook
// of concepts/collision.hpp): plain nodes run the inlined, vectorised fluid loop, covered nodes
// psm's solid collision; coverage_build includes finding those runs.
//
// Reproduce (docs/performance.md):
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON
//   cmake --build build-bench --target mrfluid_bench_psm
//   ./build-bench/bench/mrfluid_bench_psm --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <mrfluid/coupling/hydrodynamic_force.hpp>
#include <mrfluid/coupling/solid_fraction.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/psm.hpp>
#include <mrfluid/lbm/trt.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "roofline.hpp"
#include "threads.hpp"

namespace {

using vec2 = Eigen::Vector2d;
using mrfluid::bench::lbm_bytes_per_node;
using mrfluid::bench::process_bandwidth;
constexpr double tau = 0.75, radius = 3.0;

void set_counters(benchmark::State& state, double updates, std::size_t particles) {
  state.counters["MLUPS"] = benchmark::Counter(updates * 1e-6, benchmark::Counter::kIsRate);
  state.counters["roofline_pct"] =
      benchmark::Counter(updates * 100.0 / process_bandwidth().limit(lbm_bytes_per_node<double>(9)),
                         benchmark::Counter::kIsRate);
  state.counters["particles"] = double(particles);
}

struct scene {
  std::size_t nx, ny;
  bool walls;
  std::vector<vec2> x, v;
  std::vector<double> r, w;
};

/// n particles of radius 3 on a jittered rows x cols lattice filling the area (rows x cols >= n,
/// the last slots left empty), kept one radius away from walls; small random velocities.
scene make_scene(std::size_t nx, std::size_t ny, bool walls, std::size_t n) {
  scene s{nx, ny, walls, {}, {}, {}, {}};
  if (n == 0) return s;
  const double y0 = walls ? radius + 1 : 0.0, height = walls ? double(ny) - 2 * (radius + 1) : double(ny);
  const auto rows = static_cast<std::size_t>(std::lround(std::sqrt(double(n) * height / double(nx))));
  const std::size_t cols = (n + rows - 1) / rows;
  const double dx = double(nx) / double(cols), dy = height / double(rows);
  const double jitter = 0.45 * (std::min(dx, dy) - 2 * radius);
  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = k % cols, j = k / cols;
    s.x.emplace_back((double(i) + 0.5) * dx + jitter * u(gen), y0 + (double(j) + 0.5) * dy + jitter * u(gen));
    s.v.emplace_back(1e-3 * u(gen), 1e-3 * u(gen));
    s.r.push_back(radius);
    s.w.push_back(1e-4 * u(gen));
  }
  return s;
}

template <class Collision>
typename mrfluid::lattice_fluid<mrfluid::D2Q9, Collision>::params fluid_params(const scene& s) {
  typename mrfluid::lattice_fluid<mrfluid::D2Q9, Collision>::params p;
  p.extent = {s.nx, s.ny};
  p.tau = tau;
  p.check_interval = 0;  // time the kernel alone (see bench/lbm.cpp)
  if (s.walls) {
    p.boundary[1].walls = true;
    p.boundary[1].upper_velocity = {0.01, 0.0};
  }
  return p;
}

scene scene_for(const benchmark::State& state) {
  const auto nx = static_cast<std::size_t>(state.range(0)), ny = static_cast<std::size_t>(state.range(1));
  return make_scene(nx, ny, state.range(2) != 0, static_cast<std::size_t>(state.range(3)));
}

template <class Collision>
void BM_fluid(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 4);
  const scene s = scene_for(state);
  mrfluid::lattice_fluid<mrfluid::D2Q9, Collision> fluid(fluid_params<Collision>(s));
  for (auto _ : state) {
    fluid.step();
    benchmark::ClobberMemory();
  }
  set_counters(state, double(state.iterations()) * double(s.nx * s.ny), 0);
}

template <class Policy>
void BM_psm_step(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 4);
  const scene s = scene_for(state);
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{int(s.nx), int(s.ny)}, {true, !s.walls}});
  cov.build(s.x, s.r, s.v, s.w);
  mrfluid::lattice_fluid<mrfluid::D2Q9, Policy> fluid(fluid_params<Policy>(s));
  for (auto _ : state) {
    fluid.step(cov);
    benchmark::ClobberMemory();
  }
  set_counters(state, double(state.iterations()) * double(s.nx * s.ny), s.x.size());
}

template <class Policy>
void BM_psm_coupled(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 4);
  scene s = scene_for(state);
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{int(s.nx), int(s.ny)}, {true, !s.walls}});
  mrfluid::lattice_fluid<mrfluid::D2Q9, Policy> fluid(fluid_params<Policy>(s));
  mrfluid::hydrodynamic_loads<2, double> loads;
  for (auto _ : state) {
    cov.build(s.x, s.r, s.v, s.w);
    fluid.step(cov);
    mrfluid::sum_hydrodynamic_loads(cov, s.x.size(), loads);
    for (std::size_t k = 0; k < s.x.size(); ++k) s.x[k] += s.v[k];  // the particles move a little
    benchmark::ClobberMemory();
  }
  set_counters(state, double(state.iterations()) * double(s.nx * s.ny), s.x.size());
}

void BM_coverage_build(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 4);
  const scene s = scene_for(state);
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{int(s.nx), int(s.ny)}, {true, !s.walls}});
  for (auto _ : state) {
    cov.build(s.x, s.r, s.v, s.w);
    benchmark::ClobberMemory();
  }
  state.counters["particles"] = double(s.x.size());
  state.counters["entries"] = double(cov.entries().size());
  state.counters["particles_per_s"] =
      benchmark::Counter(double(state.iterations()) * double(s.x.size()), benchmark::Counter::kIsRate);
}

void register_cases() {
  namespace W = mrfluid::psm_weighting;
  namespace S = mrfluid::psm_solid;
  using seed = mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>;
  using superposition = mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::superposition>;
  using seed_trt = mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::noble_torczynski>;
  using superposition_trt = mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::superposition>;
  for (const auto& args :
       {std::vector<std::int64_t>{475, 201, 1, 341}, std::vector<std::int64_t>{2048, 2048, 0, 14836}}) {
    // every case with 1 and 2 threads (its last argument)
    const auto add = [&](const char* name, auto fn) {
      mrfluid::bench::per_thread_count(benchmark::RegisterBenchmark(name, fn)->Unit(benchmark::kMillisecond),
                                       args);
    };
    add("D2Q9_bgk", BM_fluid<mrfluid::bgk>);
    add("D2Q9_trt", BM_fluid<mrfluid::trt>);
    add("D2Q9_psm_seed_step", BM_psm_step<seed>);
    add("D2Q9_psm_trt_seed_step", BM_psm_step<seed_trt>);
    add("D2Q9_psm_superposition_step", BM_psm_step<superposition>);
    add("D2Q9_psm_trt_superposition_step", BM_psm_step<superposition_trt>);
    add("D2Q9_psm_seed_coupled", BM_psm_coupled<seed>);
    add("D2Q9_psm_trt_seed_coupled", BM_psm_coupled<seed_trt>);
    // No particle at all: the psm policy's overhead over its fluid collision when nothing is covered.
    mrfluid::bench::per_thread_count(
        benchmark::RegisterBenchmark("D2Q9_psm_no_particles_step", BM_psm_step<seed>)
            ->Unit(benchmark::kMillisecond),
        {args[0], args[1], args[2], 0});
    mrfluid::bench::per_thread_count(
        benchmark::RegisterBenchmark("D2Q9_psm_trt_no_particles_step", BM_psm_step<seed_trt>)
            ->Unit(benchmark::kMillisecond),
        {args[0], args[1], args[2], 0});
    add("coverage_build", BM_coverage_build);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_cases();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const auto& b = process_bandwidth();
  benchmark::AddCustomContext("bandwidth_best_GBps", std::to_string(b.best() * 1e-9));
  benchmark::AddCustomContext("roofline_D2Q9_double_MLUPS",
                              std::to_string(b.limit(lbm_bytes_per_node<double>(9)) * 1e-6));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
