// Accuracy against cost of collision sub-stepping (dem/respa.hpp): an elastic
// granular gas run over the time of 1e4 steps at 0.1 of the critical step, either with M = 1 ... 32
// contact sub-steps (args M:k = M:1), or plain velocity Verlet with the whole step refined k times
// (1:k, 1e4 k steps): the same physical time, so the costs compare directly. One benchmark
// iteration is the whole run; counters:
//   energy_drift   least-squares slope of the total energy x the run's duration / E(0)
//                  (observe/energy_drift.hpp);
//   end_to_end     |E_end / E_0 - 1|;
//   us_per_step    CPU time per outer step of 0.1 dt_cr (per unit of simulated time);
//   active_fraction particles sub-stepped per step / N.
// Scene: 400 spheres (R = 1 mm, steel density, E = 0.2 GPa, elastic Hertz) on a jittered square
// lattice at 20 % area fraction between a bottom and a top wall, periodic along x, Gaussian
// velocities of 0.3 m/s per component; Δt_cr at the overlap of a head-on pair at twice the fastest
// speed. The chart in docs/dem.md comes from
//   ./build/bench/mrfluid_bench_collision_tradeoff --benchmark_repetitions=3
//     --benchmark_report_aggregates_only=true --benchmark_out=tradeoff.json --benchmark_out_format=json
//   /usr/bin/python3 bench/plot_collision_tradeoff.py tradeoff.json
//   docs/images/collision_substeps_tradeoff.png
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/observe/energy_drift.hpp>

namespace {

using v2 = Eigen::Vector2d;
template <class Integ>
using gas_system = mrfluid::dem_system<2, mrfluid::hertz<>, Integ>;

// M = 1: plain velocity Verlet; M > 1: respa(M) around it.
template <class F>
auto with_integrator(std::size_t substeps, F&& f) {
  if (substeps == 1) return f(mrfluid::velocity_verlet{});
  return f(mrfluid::respa<mrfluid::velocity_verlet>(substeps));
}

template <class Integ>
gas_system<Integ> make_gas(Integ integ) {
  constexpr int side = 20;
  constexpr double R = 1e-3;
  const double m = 7.8e3 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});
  const double L = std::sqrt(side * side * std::numbers::pi * R * R / 0.2), a = L / side;
  mrfluid::particle_set<2> p;
  std::mt19937 rng(2);
  std::normal_distribution<double> gauss(0.0, 0.3);
  std::uniform_real_distribution<double> jitter(-0.2 * a, 0.2 * a);
  for (int k = 0; k < side * side; ++k)
    p.add_with_mass(v2((k % side + 0.5) * a + jitter(rng), (k / side + 0.5) * a + jitter(rng)), R, m,
                    v2(gauss(rng), gauss(rng)));
  double v_max = 0;
  for (const auto& v : p.velocity) v_max = std::max(v_max, v.norm());
  mrfluid::dem_params<double> prm;
  prm.characteristic_overlap = law.max_overlap(2 * v_max, R / 2, m / 2) / R;
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1)),
                                           mrfluid::flat_wall<2>::make(v2(0, L), v2(0, -1))};
  return {p, mrfluid::periodic_box<2>(v2(0, 0), v2(L, L), {true, false}), law, law, walls, integ, prm};
}

// The run again, untimed, with the energy recorded at every step (the scheme is deterministic:
// the same trajectory as the timed run).
struct accuracy {
  double drift, end_to_end, active_fraction;
};
template <class Integ>
accuracy measure(Integ integ, int refine, int steps) {
  auto sys = make_gas(integ);
  const double dt = sys.recommended_time_step() / refine;
  const double e0 = sys.kinetic_energy() + sys.potential_energy();
  mrfluid::energy_drift drift;
  drift.add(sys.time(), e0);
  double active = 0, e = e0;
  for (int s = 0; s < steps; ++s) {
    sys.step(dt);
    e = sys.kinetic_energy() + sys.potential_energy();
    drift.add(sys.time(), e);
    if constexpr (sys.substeps_contacts) active += static_cast<double>(sys.integrator().active_particles());
  }
  return {drift.relative(), std::abs(e / e0 - 1),
          active / (static_cast<double>(steps) * static_cast<double>(sys.particles().size()))};
}

void BM_gas_energy(benchmark::State& state) {
  const auto substeps = static_cast<std::size_t>(state.range(0));
  const auto refine = static_cast<int>(state.range(1));
  const int steps = 10000 * refine;
  for (auto _ : state) {
    with_integrator(substeps, [&](auto integ) {
      state.PauseTiming();
      auto sys = make_gas(integ);
      const double dt = sys.recommended_time_step() / refine;
      state.ResumeTiming();
      for (int s = 0; s < steps; ++s) sys.step(dt);
      benchmark::DoNotOptimize(sys.particles().position.data());
      return 0;
    });
  }
  const accuracy a = with_integrator(substeps, [&](auto integ) { return measure(integ, refine, steps); });
  state.counters["energy_drift"] = a.drift;
  state.counters["end_to_end"] = a.end_to_end;
  state.counters["active_fraction"] = a.active_fraction;
  // per step of the outer 0.1 dt_cr grid, so both series are per unit of simulated time
  state.counters["us_per_step"] = benchmark::Counter(
      1e-6 * 10000, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_gas_energy)
    ->Name("collision_tradeoff/2D_gas_400")
    ->ArgNames({"M", "k"})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({4, 1})
    ->Args({8, 1})
    ->Args({16, 1})
    ->Args({32, 1})
    ->Args({1, 2})
    ->Args({1, 4})
    ->Args({1, 8})
    ->Args({1, 16})
    ->Args({1, 32})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
