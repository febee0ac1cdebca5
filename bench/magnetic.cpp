// Cost per particle per step of the magnetic models: fixed dipoles, and mutual dipoles with the
// Gauss-Seidel (index and coloured order), Jacobi and CG policies, for 10^3-10^5 particles at 10 % and 30 %,
// 2D and 3D.
//
// One benchmark iteration is one force evaluation of a time step: every particle is displaced by
// a small random amount (1e-3 R, alternating sign, so the configuration stays put on average and
// the warm start sees a realistic change), the moments are updated (mutual: warm-started solve,
// tolerance 1e-6), and the magnetic forces are accumulated. The pair list (cell list, range
// r_c + 0.3 R skin) is built once outside the timed loop, as a Verlet list would be reused
// between rebuilds. Configurations: a jittered lattice at the given fraction (non-overlapping).
// Counters: particles_per_s (particle-steps per second), iterations (solver iterations per
// step), pairs_per_particle (pairs within r_c), ns_per_pair.
//
//   build/bench/mrfluid_bench_magnetic --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <vector>

#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/jacobi.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

#include "threads.hpp"

namespace {
using namespace mrfluid;
constexpr double pi = std::numbers::pi;

/// Gauss-Seidel in the multicolour order (parallel sweeps; gauss_seidel.hpp).
struct coloured_gauss_seidel : gauss_seidel {
  coloured_gauss_seidel() { order = sweep_order::coloured; }
};

template <int Dim>
struct scene {
  using vec = Eigen::Matrix<double, Dim, 1>;
  periodic_box<Dim> box;
  particle_set<Dim> p;
  std::vector<index_pair> pairs;
  std::vector<vec> kick;
  std::size_t pairs_in_cutoff = 0;
};

template <int Dim>
periodic_box<Dim> make_box(double L) {
  std::array<bool, Dim> per;
  per.fill(true);
  return periodic_box<Dim>(Eigen::Matrix<double, Dim, 1>::Zero(), Eigen::Matrix<double, Dim, 1>::Constant(L),
                           per);
}

template <int Dim>
scene<Dim> make_scene(std::size_t n_target, double fraction) {
  using vec = Eigen::Matrix<double, Dim, 1>;
  const double R = 1.0;
  const double vp = Dim == 2 ? pi * R * R : 4.0 / 3.0 * pi * R * R * R;
  const double a = std::pow(vp / fraction, 1.0 / Dim);  // lattice spacing
  const auto side = static_cast<int>(std::lround(std::pow(static_cast<double>(n_target), 1.0 / Dim)));
  scene<Dim> s{make_box<Dim>(a * side), {}, {}, {}, 0};
  std::mt19937_64 rng(42);
  const double jitter = 0.5 * (a - 2 * R) * 0.99;
  std::uniform_real_distribution<double> u(-jitter, jitter), k(-1e-3 * R, 1e-3 * R);
  const std::size_t n = static_cast<std::size_t>(std::pow(side, Dim));
  for (std::size_t idx = 0; idx < n; ++idx) {
    vec x;
    std::size_t rest = idx;
    for (int d = 0; d < Dim; ++d) x[d] = a * (static_cast<double>(rest % side) + 0.5) + u(rng), rest /= side;
    s.p.add(x, R, 7000.0);
    vec kk;
    for (int d = 0; d < Dim; ++d) kk[d] = k(rng);
    s.kick.push_back(kk);
  }
  cell_list<Dim> cl(s.box, 4.3 * R);
  cl.find_pairs(s.p.position, s.pairs);
  s.pairs.shrink_to_fit();  // a tight array: where a spare capacity puts it moved 3D 10^4 by 5 %
  for (const auto& pr : s.pairs)
    if (s.box.minimum_image(s.p.position[pr.i], s.p.position[pr.j]).norm() < 4 * R) ++s.pairs_in_cutoff;
  return s;
}

template <int Dim>
magnetic_properties<Dim> props() {
  magnetic_properties<Dim> mp;
  mp.mu_p = 2000 * mp.mu_f;
  mp.H0.setZero();
  mp.H0[Dim - 1] = 1.33e4;
  return mp;
}

template <int Dim, class Model>
void run(benchmark::State& state, Model& model, scene<Dim>& s) {
  std::span<const index_pair> pairs(s.pairs);
  double sign = 1;
  long iterations = 0, steps = 0;
  model.update_moments(s.p, s.box, pairs);  // start from converged moments
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.p.size(); ++i) s.p.position[i] += sign * s.kick[i];
    sign = -sign;
    try {
      iterations += model.update_moments(s.p, s.box, pairs).iterations;
    } catch (const solver_divergence& e) {
      state.SkipWithError(e.what());
      break;
    }
    for (auto& f : s.p.force) f.setZero();
    model.accumulate_forces(s.p, s.box, pairs);
    benchmark::DoNotOptimize(s.p.force.data());
    benchmark::ClobberMemory();
    ++steps;
  }
  const double n = static_cast<double>(s.p.size());
  state.counters["particles_per_s"] =
      benchmark::Counter(n * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["iterations"] = steps ? static_cast<double>(iterations) / static_cast<double>(steps) : 0.0;
  state.counters["pairs_per_particle"] = static_cast<double>(s.pairs_in_cutoff) / n;
  state.counters["ns_per_pair"] =
      benchmark::Counter(static_cast<double>(s.pairs_in_cutoff) * static_cast<double>(steps) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["N"] = n;
}

template <int Dim>
scene<Dim>& cached(std::size_t n, double fraction) {
  thread_local std::map<std::pair<std::size_t, int>, scene<Dim>> cache;
  const auto key = std::make_pair(n, static_cast<int>(std::lround(fraction * 100)));
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, make_scene<Dim>(n, fraction)).first;
  return it->second;
}

template <int Dim>
void BM_fixed(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 2);
  auto& s = cached<Dim>(static_cast<std::size_t>(state.range(0)), static_cast<double>(state.range(1)) / 100);
  fixed_dipole<Dim> model({props<Dim>(), 4.0, 0.0});
  run<Dim>(state, model, s);
}

template <int Dim, class Solver>
void BM_mutual(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 2);
  auto& s = cached<Dim>(static_cast<std::size_t>(state.range(0)), static_cast<double>(state.range(1)) / 100);
  for (auto& m : s.p.moment) m.setZero();
  Solver solver;
  solver.prm.tolerance = 1e-6;
  mutual_dipole<Dim, double, Solver> model({props<Dim>(), 4.0, 0.0, on_failure::throw_error}, solver);
  run<Dim>(state, model, s);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (long n : {1000, 10000, 100000})
    for (long f : {10, 30}) mrfluid::bench::per_thread_count(b, {n, f});
  b->Unit(benchmark::kMicrosecond);
}

// The LAMMPS lj/cut/dipole/cut comparison scene: 1000 fixed dipoles, 3D, 20 %, r_c = 4 R.
void lammps_scene(benchmark::internal::Benchmark* b) {
  mrfluid::bench::per_thread_count(b, {1000, 20});
  b->Unit(benchmark::kMicrosecond);
}

}  // namespace

BENCHMARK(BM_fixed<3>)->Apply(lammps_scene)->Name("lammps_scene/fixed_3d");
BENCHMARK(BM_mutual<3, gauss_seidel>)->Apply(lammps_scene)->Name("lammps_scene/mutual_gs_3d");
BENCHMARK(BM_fixed<2>)->Apply(sizes)->Name("fixed_2d");
BENCHMARK(BM_mutual<2, gauss_seidel>)->Apply(sizes)->Name("mutual_gs_2d");
BENCHMARK(BM_mutual<2, coloured_gauss_seidel>)->Apply(sizes)->Name("mutual_gs_coloured_2d");
BENCHMARK(BM_mutual<2, jacobi>)->Apply(sizes)->Name("mutual_jacobi_2d");
BENCHMARK(BM_mutual<2, conjugate_gradient>)->Apply(sizes)->Name("mutual_cg_2d");
BENCHMARK(BM_fixed<3>)->Apply(sizes)->Name("fixed_3d");
BENCHMARK(BM_mutual<3, gauss_seidel>)->Apply(sizes)->Name("mutual_gs_3d");
BENCHMARK(BM_mutual<3, coloured_gauss_seidel>)->Apply(sizes)->Name("mutual_gs_coloured_3d");
BENCHMARK(BM_mutual<3, jacobi>)->Apply(sizes)->Name("mutual_jacobi_3d");
BENCHMARK(BM_mutual<3, conjugate_gradient>)->Apply(sizes)->Name("mutual_cg_3d");

BENCHMARK_MAIN();
