// DEM step throughput: one full step of dem_system (Verlet-list neighbour search amortised,
// Hertz contact forces, walls none, central-difference integration, blow-up checks), single
// thread.
//
// Counters: particles_per_s      particle-steps per second;
//           contacts_per_particle contacts per particle, each contact counted once (pairs / N, the
//                                 convention of LAMMPS' half neighbour lists), mean over the run;
//           rebuilds_per_step     Verlet-list rebuilds per step.
// Scenes, periodic box, 2D (monolayer of spheres) and 3D, N = 1e3, 1e4, 1e5, area/volume
// fraction 10 % and 30 %:
//   gas    spheres on a jittered lattice with random velocities (collisions come and go);
//   chains spheres in straight chains along x, each pressed into its neighbours by 0.5 % of R
//          and oscillating along the chain: two closed contacts per particle, like a packing
//          one contact per particle, the MR-fluid structure;
//   packing a square (2D, 78.9 %) or simple cubic (3D, 52.5 %) lattice pressed together by 0.5 %
//          of R with small random velocities: 2 (2D) or 3 (3D) closed contacts per particle, the
//          scene of the LAMMPS gran/hertz/history comparison (about 2 contacts per particle).
// Time step: dem_system::recommended_time_step() (0.1 of Eq. 2.10).
//
// Friction: the same scenes with the Hertz-Mindlin law (frictional<hertz, mindlin_tangential>,
// mu = 0.5, dem/contact/frictional.hpp) under ".../friction": what the tangential springs, torques
// and the contact history cost; the time step is the frictional law's (the tangential spring is
// stiffer), so particles_per_s compare per step. dem_step/2D/packing_lammps/friction is the scene
// of bench/lammps_friction.py (the square packing, not restored, velocity Verlet like LAMMPS'
// nve/sphere) under Google Benchmark; the LAMMPS comparison itself runs
// bench/peers/friction_packing.cpp from the state file both codes read.
//
// Reproduce (docs/performance.md):
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMRFLUID_NATIVE=ON
//   cmake --build build-bench --target mrfluid_bench_dem
//   ./build-bench/bench/mrfluid_bench_dem --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <type_traits>
#include <vector>

#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

#include "threads.hpp"

namespace {

constexpr double R = 1e-3, rho = 7.8e3;
const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});
using friction_law = mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>>;
const friction_law rough({{2e8, 0.3}, {2e8, 0.3, 0.5}});

template <class Law>
const Law& law_of() {
  if constexpr (std::is_same_v<Law, friction_law>) {
    return rough;
  } else {
    return law;
  }
}

template <int Dim>
using vec = Eigen::Matrix<double, Dim, 1>;

template <int Dim>
double sphere_measure() {
  return Dim == 2 ? std::numbers::pi * R * R : 4.0 / 3.0 * std::numbers::pi * R * R * R;
}

// gas: a jittered simple lattice of n^Dim sites at fraction phi, random velocities ~0.1 m/s
template <int Dim, class Integ = mrfluid::central_difference, class Law = mrfluid::hertz<>>
mrfluid::dem_system<Dim, Law, Integ> gas(std::size_t target, double phi, mrfluid::dem_params<double> prm = {},
                                         Integ integ = {}) {
  const auto side = static_cast<std::size_t>(std::llround(std::pow(double(target), 1.0 / Dim)));
  const double a = std::pow(sphere_measure<Dim>() / phi, 1.0 / Dim);  // lattice spacing
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  mrfluid::particle_set<Dim> p;
  const double jitter = 0.45 * (a - 2.02 * R);
  std::size_t count = 1;
  for (int k = 0; k < Dim; ++k) count *= side;
  p.reserve(count);
  for (std::size_t s = 0; s < count; ++s) {
    vec<Dim> x, v;
    std::size_t rest = s;
    for (int k = 0; k < Dim; ++k) {
      x[k] = (double(rest % side) + 0.5) * a + jitter * u(rng);
      rest /= side;
      v[k] = 0.1 * u(rng);
    }
    p.add_with_mass(x, R, rho * (Dim == 2 ? 4.0 / 3.0 * std::numbers::pi * R * R * R : sphere_measure<Dim>()),
                    v);
  }
  const mrfluid::periodic_box<Dim> box(vec<Dim>::Zero(), vec<Dim>::Constant(double(side) * a), {});
  std::array<bool, Dim> periodic;
  periodic.fill(true);
  return {p, mrfluid::periodic_box<Dim>(box.lower(), box.upper(), periodic), law_of<Law>(), integ, prm};
}

// chains along x: side_x particles per chain, chains on a (Dim-1)-dimensional grid
template <int Dim, class Law = mrfluid::hertz<>>
mrfluid::dem_system<Dim, Law> chains(std::size_t target, double phi) {
  const double spacing = 2.0 * R * (1.0 - 0.0025);  // overlap 0.5 % of R
  const std::size_t per_chain = 50;
  const std::size_t n_chains = target / per_chain;
  const double cross = std::pow(sphere_measure<Dim>() / (phi * spacing), 1.0 / (Dim - 1));  // chain spacing
  const auto side = static_cast<std::size_t>(std::llround(std::pow(double(n_chains), 1.0 / (Dim - 1))));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  mrfluid::particle_set<Dim> p;
  std::size_t chains_total = Dim == 2 ? side : side * side;
  p.reserve(chains_total * per_chain);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  for (std::size_t c = 0; c < chains_total; ++c) {
    for (std::size_t k = 0; k < per_chain; ++k) {
      vec<Dim> x, v = vec<Dim>::Zero();
      x[0] = (double(k) + 0.5) * spacing;
      x[1] = (double(c % side) + 0.5) * cross;
      if constexpr (Dim == 3) x[2] = (double(c / side) + 0.5) * cross;
      v[0] = 1e-3 * u(rng);
      p.add_with_mass(x, R, m, v);
    }
  }
  vec<Dim> upper = vec<Dim>::Constant(double(side) * cross);
  upper[0] = double(per_chain) * spacing;
  std::array<bool, Dim> periodic;
  periodic.fill(true);
  return {p, mrfluid::periodic_box<Dim>(vec<Dim>::Zero(), upper, periodic), law_of<Law>()};
}

// packing: side^Dim sites at spacing 2R (1 - 0.0025), periodic
template <int Dim, class Law = mrfluid::hertz<>, class Integ = mrfluid::central_difference>
mrfluid::dem_system<Dim, Law, Integ> packing(std::size_t target) {
  const auto side = static_cast<std::size_t>(std::llround(std::pow(double(target), 1.0 / Dim)));
  const double a = 2.0 * R * (1.0 - 0.0025);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  mrfluid::particle_set<Dim> p;
  std::size_t count = 1;
  for (int k = 0; k < Dim; ++k) count *= side;
  p.reserve(count);
  const double m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  for (std::size_t s = 0; s < count; ++s) {
    vec<Dim> x, v;
    std::size_t rest = s;
    for (int k = 0; k < Dim; ++k) {
      x[k] = (double(rest % side) + 0.5) * a;
      rest /= side;
      v[k] = 1e-4 * u(rng);
    }
    p.add_with_mass(x, R, m, v);
  }
  std::array<bool, Dim> periodic;
  periodic.fill(true);
  return {p, mrfluid::periodic_box<Dim>(vec<Dim>::Zero(), vec<Dim>::Constant(double(side) * a), periodic),
          law_of<Law>(), Integ{}};
}

enum class scene { gas, chains, packing };

template <int Dim, scene S, class Law = mrfluid::hertz<>>
void BM_dem_step(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 2);
  const auto n = static_cast<std::size_t>(state.range(0));
  const double phi = double(state.range(1)) / 100.0;
  auto sys = S == scene::chains ? chains<Dim, Law>(n, phi)
             : S == scene::gas  ? gas<Dim, mrfluid::central_difference, Law>(n, phi)
                                : packing<Dim, Law>(n);
  const double dt = sys.recommended_time_step();
  for (int s = 0; s < 20; ++s) sys.step(dt);  // warm-up: forces, first list, caches
  const std::size_t rebuilds0 = sys.neighbours().rebuilds();
  double contacts = 0, steps = 0;
  // A pressed square/cubic lattice of frictionless spheres is unstable to shear: the packing is
  // restored (untimed) every 200 steps so that it keeps its contacts.
  const auto initial = sys.particles();
  std::size_t since_restore = 0;
  for (auto _ : state) {
    if (S == scene::packing && ++since_restore == 200) {
      state.PauseTiming();
      sys.particles() = initial;
      sys.reset();
      since_restore = 0;
      state.ResumeTiming();
    }
    sys.step(dt);
    contacts += double(sys.contacts());
    steps += 1;
  }
  const double np = double(sys.particles().size());
  state.counters["N"] = np;
  state.counters["particles_per_s"] = benchmark::Counter(np * steps, benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] = contacts / (steps * np);
  state.counters["rebuilds_per_step"] = double(sys.neighbours().rebuilds() - rebuilds0) / steps;
}

// The LAMMPS comparison scene (bench/lammps_friction.sh): the square packing with Hertz-Mindlin
// friction, velocity Verlet, never restored (the friction keeps it), the same steps as LAMMPS.
void BM_lammps_packing(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 1);
  auto sys = packing<2, friction_law, mrfluid::velocity_verlet>(static_cast<std::size_t>(state.range(0)));
  const double dt = sys.recommended_time_step();
  for (int s = 0; s < 20; ++s) sys.step(dt);
  double contacts = 0, steps = 0;
  for (auto _ : state) {
    sys.step(dt);
    contacts += double(sys.contacts());
    steps += 1;
  }
  const double np = double(sys.particles().size());
  state.counters["N"] = np;
  state.counters["dt_s"] = dt;
  state.counters["particles_per_s"] = benchmark::Counter(np * steps, benchmark::Counter::kIsRate);
  state.counters["contacts_per_particle"] = contacts / (steps * np);
}

// Collision sub-stepping (dem/respa.hpp) on the 2D gas around velocity Verlet:
// the price of integrating the colliding particles at dt / M. active_fraction = particles
// sub-stepped per step / N.
void BM_collision_substeps(benchmark::State& state) {
  const auto threads = mrfluid::bench::threads_of(state, 3);
  const auto n = static_cast<std::size_t>(state.range(0));
  const double phi = double(state.range(1)) / 100.0;
  using respa = mrfluid::respa<mrfluid::velocity_verlet>;
  auto sys = gas<2, respa>(n, phi, {}, respa(static_cast<std::size_t>(state.range(2))));
  const double dt = sys.recommended_time_step();
  for (int s = 0; s < 20; ++s) sys.step(dt);
  double active = 0, steps = 0;
  for (auto _ : state) {
    sys.step(dt);
    active += double(sys.integrator().active_particles());
    steps += 1;
  }
  const double np = double(sys.particles().size());
  state.counters["particles_per_s"] = benchmark::Counter(np * steps, benchmark::Counter::kIsRate);
  state.counters["active_fraction"] = active / (steps * np);
}

void args(benchmark::internal::Benchmark* b) {
  for (long phi : {10, 30})
    for (long n : {1000, 10000, 100000}) mrfluid::bench::per_thread_count(b, {n, phi});
  b->ArgNames({"N", "phi_pct", "threads"})->Unit(benchmark::kMicrosecond)->MinTime(0.3);
}
void packing_args(benchmark::internal::Benchmark* b) {
  for (long n : {1000, 10000, 100000}) mrfluid::bench::per_thread_count(b, {n, 0});
  b->ArgNames({"N", "phi_pct", "threads"})->Unit(benchmark::kMicrosecond)->MinTime(0.3);
}

BENCHMARK_TEMPLATE(BM_dem_step, 2, scene::gas)->Name("dem_step/2D/gas")->Apply(args);
BENCHMARK(BM_collision_substeps)
    ->Name("dem_step/2D/gas/collision_substeps")
    ->ArgsProduct({{10000}, {10, 30}, {1, 4, 16}, mrfluid::bench::thread_counts()})
    ->UseRealTime()
    ->ArgNames({"N", "phi_pct", "M", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(0.3);
BENCHMARK_TEMPLATE(BM_dem_step, 2, scene::chains)->Name("dem_step/2D/chains")->Apply(args);
BENCHMARK_TEMPLATE(BM_dem_step, 2, scene::packing)->Name("dem_step/2D/packing")->Apply(packing_args);
BENCHMARK_TEMPLATE(BM_dem_step, 3, scene::gas)->Name("dem_step/3D/gas")->Apply(args);
BENCHMARK_TEMPLATE(BM_dem_step, 3, scene::chains)->Name("dem_step/3D/chains")->Apply(args);
BENCHMARK_TEMPLATE(BM_dem_step, 3, scene::packing)->Name("dem_step/3D/packing")->Apply(packing_args);
BENCHMARK_TEMPLATE(BM_dem_step, 2, scene::chains, friction_law)
    ->Name("dem_step/2D/chains/friction")
    ->Apply(args);
BENCHMARK_TEMPLATE(BM_dem_step, 2, scene::packing, friction_law)
    ->Name("dem_step/2D/packing/friction")
    ->Apply(packing_args);
BENCHMARK_TEMPLATE(BM_dem_step, 3, scene::chains, friction_law)
    ->Name("dem_step/3D/chains/friction")
    ->Apply(args);
BENCHMARK_TEMPLATE(BM_dem_step, 3, scene::packing, friction_law)
    ->Name("dem_step/3D/packing/friction")
    ->Apply(packing_args);
BENCHMARK(BM_lammps_packing)
    ->Name("dem_step/2D/packing_lammps/friction")
    ->Apply([](auto* b) {
      for (long n : {1024, 10000}) mrfluid::bench::per_thread_count(b, {n});
    }) -> ArgNames({"N", "threads"}) -> Unit(benchmark::kMicrosecond) -> Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
