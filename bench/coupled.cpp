// Benchmarks of the coupled stepper on the seed's shear scene (Section 6.2): a 475 x 201 D2Q9
// lattice (h = 0.5 um) between a fixed bottom and a moving top wall, 341 particles (10 % area
// fraction, R = 3 h), PSM coupling, Hertz contact with iron's E and nu, dipole forces.
//
//   BM_coupled_seed_shear/mutual   the full scene with mutual dipoles (Gauss-Seidel): steps_per_s
//   BM_coupled_seed_shear/mutual_aa  the same with the in-place AA streaming
//   BM_stepper/fixed               the stepper with fixed dipoles
//   BM_hand_composed/fixed         the same work written out by hand from the same components, in
//                                  the same order (map particles, PSM fluid step, sum loads, DEM
//                                  sub-steps with contacts + dipoles + held loads): the ratio
//                                  BM_stepper / BM_hand_composed is the cost of the policy machinery.
// Run: build/bench/mrfluid_bench_coupled --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>

#include "seed_shear_scene.hpp"
#include "threads.hpp"

namespace {

using namespace mrfluid;
using V2 = Eigen::Vector2d;

using namespace bench::seed_shear;

using psm_t = psm<bgk, psm_weighting::noble_torczynski, psm_solid::noble_torczynski>;
using fluid_t = lattice_fluid<D2Q9, psm_t, double>;
using dem_t = dem_system<2, hertz<double>, central_difference>;

template <class Streaming = two_lattice>
lattice_fluid<D2Q9, psm_t, double, Streaming> make_fluid() {
  return lattice_fluid<D2Q9, psm_t, double, Streaming>(fluid());
}

dem_t make_dem() { return dem_t(particles(), box(), pair_law(), wall_law(), walls()); }

magnetic_properties<2> seed_magnetism() { return magnetism(); }

template <class Magnet, class Streaming = two_lattice>
using stepper_t = coupled_stepper<D2Q9, psm_t, hertz<double>, Magnet, central_difference, resolved_lattice,
                                  double, Streaming>;

void set_counters(benchmark::State& state, int substeps) {
  state.counters["steps_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MLUPS"] =
      benchmark::Counter(double(state.iterations()) * double(nx * ny) * 1e-6, benchmark::Counter::kIsRate);
  state.counters["substeps"] = substeps;
}

template <class Streaming>
void BM_coupled_seed_shear(benchmark::State& state) {
  const auto threads = bench::threads_of(state, 0);
  using magnet = mutual_dipole<2>;
  auto dem = make_dem();
  const double dt_dem = dem.recommended_time_step();
  stepper_t<magnet, Streaming> s(
      make_fluid<Streaming>(), units(), std::move(dem),
      magnet({seed_magnetism(), 4.0, 0.0, on_failure::fall_back}, gauss_seidel{{1e-5, 100}}), dt_dem);
  for (int k = 0; k < 5; ++k) s.step();  // warm: neighbour lists and coverage at capacity
  for (auto _ : state) s.step();
  set_counters(state, s.substeps());
  state.counters["gs_iterations"] = s.last_magnetic_report().iterations;
}
BENCHMARK(BM_coupled_seed_shear<two_lattice>)
    ->Name("BM_coupled_seed_shear/mutual")
    ->ArgName("threads")
    ->Apply([](auto* b) { bench::per_thread_count(b); }) -> Unit(benchmark::kMillisecond);
// the same scene with the in-place AA streaming (one population array: half the memory traffic)
BENCHMARK(BM_coupled_seed_shear<aa_pattern>)
    ->Name("BM_coupled_seed_shear/mutual_aa")
    ->ArgName("threads")
    ->Apply([](auto* b) { bench::per_thread_count(b); }) -> Unit(benchmark::kMillisecond);

void BM_stepper(benchmark::State& state) {
  const auto threads = bench::threads_of(state, 0);
  using magnet = fixed_dipole<2>;
  auto dem = make_dem();
  const double dt_dem = dem.recommended_time_step();
  stepper_t<magnet> s(make_fluid(), units(), std::move(dem), magnet({seed_magnetism()}), dt_dem);
  for (int k = 0; k < 5; ++k) s.step();
  for (auto _ : state) s.step();
  set_counters(state, s.substeps());
}
BENCHMARK(BM_stepper)
    ->Name("BM_stepper/fixed")
    ->ArgName("threads")
    ->Apply([](auto* b) { bench::per_thread_count(b); }) -> Unit(benchmark::kMillisecond);

// The same work as BM_stepper/fixed, composed by hand from the same components.
void BM_hand_composed(benchmark::State& state) {
  const auto threads = bench::threads_of(state, 0);
  fluid_t fluid = make_fluid();
  dem_t dem = make_dem();
  fixed_dipole<2> magnet({seed_magnetism()});
  const coupling_units<2> cu(units());
  solid_coverage<2> coverage(lattice_extent<2>{{int(nx), int(ny)}, {true, false}});
  verlet_list<2> pairs(dem.box(), magnet.cutoff(dem.particles()), 0.25 * R);
  const double dt = units().time_step();
  const int ns = subcycle_count(dt, dem.recommended_time_step());
  const double dts = dt / ns;
  std::vector<V2> x(n_particles), v(n_particles);
  std::vector<double> r(n_particles), w(n_particles);
  hydrodynamic_loads<2> loads;
  loads.resize(n_particles);
  auto magnetic = [&](particle_set<2>& p) {
    pairs.update(p.position);
    (void)magnet.update_moments(p, dem.box(), pairs.pairs());
    magnet.accumulate_forces(p, dem.box(), pairs.pairs());
  };
  auto fluid_step = [&](const particle_set<2>& p) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      x[i] = p.position[i] / h;
      r[i] = p.radius[i] / h;
      v[i] = p.velocity[i] * (dt / h);
      w[i] = p.omega[i] * dt;
    }
    coverage.build(x, r, v, w);
    fluid.step(coverage);
    sum_hydrodynamic_loads(coverage, p.size(), loads);
  };
  dem.evaluate_initial_contacts();
  magnetic(dem.particles());
  dem.complete_initial_forces();
  auto one_step = [&] {
    auto& p = dem.particles();
    for (int k = 0; k < ns; ++k) {
      dem.advance(dts);
      dem.evaluate_contacts();
      magnetic(p);
      if (k == 0) fluid_step(p);
      add_hydrodynamic_loads(loads, cu, p);
      dem.finish_step(dts);
    }
  };
  for (int k = 0; k < 5; ++k) one_step();
  for (auto _ : state) one_step();
  set_counters(state, ns);
}
BENCHMARK(BM_hand_composed)
    ->Name("BM_hand_composed/fixed")
    ->ArgName("threads")
    ->Apply([](auto* b) { bench::per_thread_count(b); }) -> Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
