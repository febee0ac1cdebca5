// Magnetic model cost per particle per step: fixed_dipole, mutual_dipole (Gauss-Seidel, warm
// start), cutoff_tabulated (fixed moments: exact two-body table) and cutoff_tabulated with mutual
// moments, single thread. One "step" is update_moments + accumulate_forces on a pair list within
// r_c = 4R built beforehand (the neighbour search is the same for all models and not timed).
//
// Counter: particles_per_s   particle-steps per second.
// Scenes: periodic 2D monolayer (spheres with in-plane moments, the seed's setting) and 3D, random
// non-overlapping spheres (gap >= 0.01 R) at area/volume fraction 10 % and 30 %, N = 2000,
// mu_r = 2000, field along the last axis. Each step moves the particles between two configurations
// 1e-3 R apart, so the mutual solve is warm-started from a nearby state as in a run.
//
// With --accuracy=FILE the program instead writes the two-body force error of each model against
// the exact two-sphere solution over the gap (FILE) and the many-body error on 3- and 5-sphere
// chains against the exact collinear solution (FILE.chains.csv), for
// scripts/plot_magnetic_accuracy.py, and exits. Reproduce the charts (docs/two_sphere.md):
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release
//   cmake --build build-bench --target mrfluid_bench_tabulated
//   python3 scripts/plot_magnetic_accuracy.py build-bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/magnetic/collinear_spheres.hpp>
#include <mrfluid/magnetic/cutoff_tabulated.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <mrfluid/magnetic/two_sphere.hpp>

#include "threads.hpp"

namespace {

constexpr double pi = std::numbers::pi;
constexpr double mu0 = 4e-7 * pi;
constexpr double R = 1.5e-6;
constexpr double mu_r_bench = 2000;

template <int Dim>
using vec = Eigen::Matrix<double, Dim, 1>;

template <int Dim>
mrfluid::magnetic_properties<Dim> props(double mu_r) {
  mrfluid::magnetic_properties<Dim> mp;
  mp.mu_f = mu0;
  mp.mu_p = mu_r * mu0;
  mp.H0.setZero();
  mp.H0[Dim - 1] = 1.33e4;
  return mp;
}

const mrfluid::two_sphere_table& table(double mu_r) {
  static std::map<double, mrfluid::two_sphere_table> cache;
  auto it = cache.find(mu_r);
  if (it == cache.end()) it = cache.emplace(mu_r, mrfluid::two_sphere_table::build(mu_r, {})).first;
  return it->second;
}

template <int Dim>
struct scene {
  mrfluid::periodic_box<Dim> box;
  mrfluid::particle_set<Dim> p;
  std::vector<vec<Dim>> x0, x1;
  std::vector<mrfluid::index_pair> pairs;
};

template <int Dim>
scene<Dim> make_scene(std::size_t n, double phi) {
  const double measure = Dim == 2 ? pi * R * R : 4.0 / 3.0 * pi * R * R * R;
  const double side = std::pow(double(n) * measure / phi, 1.0 / Dim);
  std::array<bool, Dim> periodic;
  periodic.fill(true);
  scene<Dim> s{
      mrfluid::periodic_box<Dim>(vec<Dim>::Zero(), vec<Dim>::Constant(side), periodic), {}, {}, {}, {}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, side);
  while (s.p.size() < n) {  // random sequential addition, brute force (N = 2000)
    vec<Dim> x;
    for (int k = 0; k < Dim; ++k) x[k] = u(rng);
    bool ok = true;
    for (std::size_t k = 0; k < s.p.size() && ok; ++k)
      ok = s.box.minimum_image(s.p.position[k], x).norm() >= 2.01 * R;
    if (ok) s.p.add(x, R, 7000.0);
  }
  s.x0 = s.p.position;
  s.x1 = s.p.position;
  std::normal_distribution<double> g(0.0, 1e-3 * R);
  for (auto& x : s.x1)
    for (int k = 0; k < Dim; ++k) x[k] += g(rng);
  mrfluid::cell_list<Dim> cl(s.box, 4.1 * R);
  s.pairs = cl.find_pairs(s.p.position);
  return s;
}

template <int Dim, class Model>
void run(benchmark::State& state, Model& model) {
  const auto threads = mrfluid::bench::threads_of(state, 2);
  auto s = make_scene<Dim>(static_cast<std::size_t>(state.range(0)), double(state.range(1)) / 100.0);
  model.update_moments(s.p, s.box, s.pairs);
  bool flip = false;
  for (auto _ : state) {
    s.p.position = flip ? s.x0 : s.x1;  // same cost for every model
    flip = !flip;
    model.update_moments(s.p, s.box, s.pairs);
    model.accumulate_forces(s.p, s.box, s.pairs);
    benchmark::DoNotOptimize(s.p.force.data());
  }
  state.counters["particles_per_s"] =
      benchmark::Counter(double(s.p.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["pairs_per_particle"] = double(s.pairs.size()) / double(s.p.size());
}

template <int Dim>
void BM_fixed(benchmark::State& state) {
  mrfluid::fixed_dipole<Dim> m({props<Dim>(mu_r_bench), 4.0, 0.0});
  run<Dim>(state, m);
}
template <int Dim>
void BM_mutual(benchmark::State& state) {
  typename mrfluid::mutual_dipole<Dim>::params p;
  p.magnetic = props<Dim>(mu_r_bench);
  mrfluid::mutual_dipole<Dim> m(p, mrfluid::gauss_seidel{{1e-6, 200}});
  run<Dim>(state, m);
}
template <int Dim>
void BM_tabulated(benchmark::State& state) {
  typename mrfluid::cutoff_tabulated<Dim>::params p;
  p.magnetic = props<Dim>(mu_r_bench);
  mrfluid::cutoff_tabulated<Dim> m(p, table(mu_r_bench));
  run<Dim>(state, m);
}
template <int Dim>
void BM_tabulated_mutual(benchmark::State& state) {
  using model = mrfluid::cutoff_tabulated<Dim, double, mrfluid::mutual_moments<>>;
  typename model::params p;
  p.magnetic = props<Dim>(mu_r_bench);
  model m(p, table(mu_r_bench));
  run<Dim>(state, m);
}

void args(benchmark::internal::Benchmark* b) {
  for (long phi : {10, 30}) mrfluid::bench::per_thread_count(b, {2000, phi});
  b->ArgNames({"N", "phi_pct", "threads"})->Unit(benchmark::kMicrosecond)->MinTime(0.3);
}

BENCHMARK_TEMPLATE(BM_fixed, 2)->Name("magnetic/2D/fixed")->Apply(args);
BENCHMARK_TEMPLATE(BM_mutual, 2)->Name("magnetic/2D/mutual_gs")->Apply(args);
BENCHMARK_TEMPLATE(BM_tabulated, 2)->Name("magnetic/2D/tabulated")->Apply(args);
BENCHMARK_TEMPLATE(BM_tabulated_mutual, 2)->Name("magnetic/2D/tabulated_mutual")->Apply(args);
BENCHMARK_TEMPLATE(BM_fixed, 3)->Name("magnetic/3D/fixed")->Apply(args);
BENCHMARK_TEMPLATE(BM_mutual, 3)->Name("magnetic/3D/mutual_gs")->Apply(args);
BENCHMARK_TEMPLATE(BM_tabulated, 3)->Name("magnetic/3D/tabulated")->Apply(args);
BENCHMARK_TEMPLATE(BM_tabulated_mutual, 3)->Name("magnetic/3D/tabulated_mutual")->Apply(args);

// ---- many-body error on short chains (tests/validation/magnetic/test_many_body.cpp's table) -----
template <class Model>
std::vector<Eigen::Vector3d> chain_forces(Model& m, const std::vector<double>& z) {
  mrfluid::particle_set<3> p;
  for (double zi : z) p.add(Eigen::Vector3d(0, 0, zi), 1.0, 1.0);
  const mrfluid::periodic_box<3> box(Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100), {});
  std::vector<mrfluid::index_pair> pairs;
  for (std::uint32_t i = 0; i < z.size(); ++i)
    for (std::uint32_t j = i + 1; j < z.size(); ++j) pairs.push_back({i, j});
  m.update_moments(p, box, pairs);
  m.accumulate_forces(p, box, pairs);
  return p.force;
}

double chain_error(const std::vector<Eigen::Vector3d>& f, const std::vector<Eigen::Vector3d>& exact) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    num = std::max(num, (f[i] - exact[i]).norm());
    den = std::max(den, exact[i].norm());
  }
  return num / den;
}

int write_chain_accuracy(const std::string& path) {
  std::ofstream out(path);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    return 1;
  }
  out << "mu_r,spheres,gap_over_a,psi_deg,err_fixed,err_mutual,err_tabulated,err_tabulated_mutual\n";
  constexpr double rc = 12.0;  // every pair of the chain interacts
  for (double mu_r : {5.0, 100.0, 2000.0}) {
    for (int n : {3, 5}) {
      for (double gap : {0.01, 0.1, 0.5}) {
        std::vector<double> z;
        for (int i = 0; i < n; ++i) z.push_back(i * (2 + gap));
        const mrfluid::collinear_result ex = mrfluid::collinear_sphere_solver(mu_r).solve(z);
        for (double psi_deg : {0.0, 45.0, 90.0}) {
          const double psi = psi_deg * pi / 180;
          std::vector<Eigen::Vector3d> exact(z.size());
          for (std::size_t i = 0; i < z.size(); ++i) exact[i] = mu0 * ex.force(i, psi);
          mrfluid::magnetic_properties<3> mp;
          mp.mu_f = mu0;
          mp.mu_p = mu_r * mu0;
          mp.H0 = Eigen::Vector3d(std::sin(psi), 0, std::cos(psi));
          mrfluid::fixed_dipole<3> fd({mp, 4.0, rc});
          typename mrfluid::mutual_dipole<3>::params mpp;
          mpp.magnetic = mp;
          mpp.cutoff = rc;
          mrfluid::mutual_dipole<3> md(mpp, mrfluid::gauss_seidel{{1e-12, 500}});
          typename mrfluid::cutoff_tabulated<3>::params tp;
          tp.magnetic = mp;
          tp.cutoff = rc;
          mrfluid::cutoff_tabulated<3> tf(tp, table(mu_r));
          using tm_model = mrfluid::cutoff_tabulated<3, double, mrfluid::mutual_moments<>>;
          typename tm_model::params tmp;
          tmp.magnetic = mp;
          tmp.cutoff = rc;
          tm_model tm(tmp, table(mu_r));
          out << mu_r << ',' << n << ',' << gap << ',' << psi_deg << ','
              << chain_error(chain_forces(fd, z), exact) << ',' << chain_error(chain_forces(md, z), exact)
              << ',' << chain_error(chain_forces(tf, z), exact) << ','
              << chain_error(chain_forces(tm, z), exact) << '\n';
        }
      }
    }
  }
  return 0;
}

// ---- accuracy of an isolated pair -------------------------------------------------------------
// For each mu_r and gap: the largest force error over the field angle theta in [0, 90] deg,
// |F_model(theta) - F_exact(theta)| / max_theta |F_exact(theta)|, of the fixed dipole
// (f = 1), mutual dipole (closed form) and tabulated (interpolated table) models; the exact
// value is the two-sphere solver's. Also the table's own interpolation error at the same gaps.
int write_accuracy(const std::string& path) {
  std::ofstream out(path);
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    return 1;
  }
  out << "mu_r,gap_over_a,multipoles,f_par,f_perp,f_gamma,err_fixed,err_mutual,err_tabulated,err_tabulated_"
         "mutual,"
         "err_table_interp\n";
  out.precision(10);
  for (double mu_r : {5.0, 100.0, 2000.0}) {
    const mrfluid::two_sphere_solver solver(mu_r);
    const mrfluid::two_sphere_table& t = table(mu_r);
    const double beta = (mu_r - 1) / (mu_r + 2);
    for (int i = 0; i <= 120; ++i) {
      const double gap = std::pow(10.0, -3.0 + 4.0 * i / 120.0);  // 1e-3 .. 10
      const double d = 2 + gap;
      const mrfluid::two_sphere_result e = solver.solve(d);
      const double x = beta / (d * d * d);
      const double p = 1 / (1 - 2 * x), q = 1 / (1 + x);
      const mrfluid::two_sphere_factors tf = t(d);
      const bool in_table = d <= t.max_distance();
      // beyond the table the tabulated model is the point dipole (f = 1)
      const double tp = in_table ? tf.f_par : 1, tq = in_table ? tf.f_perp : 1,
                   tg = in_table ? tf.f_gamma : 1;
      double emax = 0, ef = 0, em = 0, et = 0, etm = 0;
      for (int k = 0; k <= 90; ++k) {
        const double th = k * pi / 180, c = std::cos(th), s = std::sin(th);
        const auto F = [&](double fp, double fq, double fg) {
          return std::hypot(-2 * fp * c * c + fq * s * s, fg * 2 * s * c);
        };
        const auto dF = [&](double fp, double fq, double fg) {
          return std::hypot(-2 * (fp - e.f_par) * c * c + (fq - e.f_perp) * s * s,
                            (fg - e.f_gamma) * 2 * s * c);
        };
        emax = std::max(emax, F(e.f_par, e.f_perp, e.f_gamma));
        ef = std::max(ef, dF(1, 1, 1));
        em = std::max(em, dF(p * p, q * q, p * q));
        et = std::max(et, dF(tp, tq, tg));
        // tabulated + mutual moments: exact pair inside the table, mutual dipoles beyond
        etm = std::max(etm, in_table ? dF(tf.f_par, tf.f_perp, tf.f_gamma) : dF(p * p, q * q, p * q));
      }
      const double interp =
          in_table ? std::max({std::abs(tf.f_par / e.f_par - 1), std::abs(tf.f_perp / e.f_perp - 1),
                               std::abs(tf.f_gamma / e.f_gamma - 1)})
                   : 0.0;
      out << mu_r << ',' << gap << ',' << e.multipoles << ',' << e.f_par << ',' << e.f_perp << ','
          << e.f_gamma << ',' << ef / emax << ',' << em / emax << ',' << et / emax << ',' << etm / emax << ','
          << interp << '\n';
    }
  }
  return write_chain_accuracy(path + ".chains.csv");
}

}  // namespace

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    if (std::strncmp(argv[a], "--accuracy=", 11) == 0) return write_accuracy(argv[a] + 11);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
