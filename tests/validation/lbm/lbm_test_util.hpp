// Helpers shared by the LBM validation tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/trt.hpp>
#include <vector>

namespace lbm_test {

template <class L, class Real, class S>
using fluid = mrfluid::lattice_fluid<L, mrfluid::bgk, Real, S>;

// Every physics test runs on both streaming schemes and both floating-point types.
using d2_double_pull = fluid<mrfluid::D2Q9, double, mrfluid::two_lattice>;
using d2_double_aa = fluid<mrfluid::D2Q9, double, mrfluid::aa_pattern>;
using d2_float_pull = fluid<mrfluid::D2Q9, float, mrfluid::two_lattice>;
using d2_float_aa = fluid<mrfluid::D2Q9, float, mrfluid::aa_pattern>;
using d3_double_pull = fluid<mrfluid::D3Q19, double, mrfluid::two_lattice>;

// The same with the TRT collision (Lambda = 3/16).
template <class L, class Real, class S>
using trt_fluid = mrfluid::lattice_fluid<L, mrfluid::trt, Real, S>;
using t2_double_pull = trt_fluid<mrfluid::D2Q9, double, mrfluid::two_lattice>;
using t2_double_aa = trt_fluid<mrfluid::D2Q9, double, mrfluid::aa_pattern>;
using t2_float_aa = trt_fluid<mrfluid::D2Q9, float, mrfluid::aa_pattern>;
using t3_double_pull = trt_fluid<mrfluid::D3Q19, double, mrfluid::two_lattice>;
using t3_double_aa = trt_fluid<mrfluid::D3Q19, double, mrfluid::aa_pattern>;
using d3_double_aa = fluid<mrfluid::D3Q19, double, mrfluid::aa_pattern>;
using d3_float_pull = fluid<mrfluid::D3Q19, float, mrfluid::two_lattice>;
using d3_float_aa = fluid<mrfluid::D3Q19, float, mrfluid::aa_pattern>;

template <class F>
constexpr bool is_double = std::is_same_v<typename F::real, double>;

/// Velocity component `comp` along a line of nodes x = 0, varying axis `axis` (other coords 0).
template <class F>
std::vector<double> profile(const F& f, std::size_t axis, std::size_t comp) {
  std::vector<double> u(f.extent()[axis]);
  for (std::size_t j = 0; j < u.size(); ++j) {
    typename F::coordinates c{};
    c[axis] = j;
    u[j] = double(f.at(c).u[comp]);
  }
  return u;
}

/// Runs until the largest change of the profile over `chunk` steps is below tol * max|u|
/// (or max_steps). Returns the steps run.
template <class F>
std::size_t run_to_steady(F& f, std::size_t axis, std::size_t comp, double tol, std::size_t max_steps,
                          std::size_t chunk = 200) {
  std::vector<double> prev = profile(f, axis, comp);
  while (f.steps_done() < max_steps) {
    f.run(chunk);
    const std::vector<double> now = profile(f, axis, comp);
    double change = 0, umax = 0;
    for (std::size_t j = 0; j < now.size(); ++j) {
      change = std::max(change, std::abs(now[j] - prev[j]));
      umax = std::max(umax, std::abs(now[j]));
    }
    prev = now;
    if (change <= tol * umax) break;
  }
  return f.steps_done();
}

inline double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

/// A periodic box with a smooth density and velocity perturbation (conservation tests of every
/// collision): 16 x 12 (2D) or 8 x 6 x 5 (3D), tau = 0.7, body force force_x along x.
template <class F>
F perturbed_box(double force_x) {
  typename F::params p;
  if constexpr (F::D == 2) {
    p.extent = {16, 12};
  } else {
    p.extent = {8, 6, 5};
  }
  p.tau = typename F::real(0.7);
  p.body_force[0] = typename F::real(force_x);
  F f(p);
  f.initialize([](const typename F::coordinates& c) {
    const double x = double(c[0]), y = double(c[1]);
    typename F::state s{};
    s.rho = typename F::real(1 + 0.01 * std::sin(0.7 * x + 0.3 * y));
    s.u[0] = typename F::real(0.02 + 0.01 * std::cos(0.5 * y));
    s.u[1] = typename F::real(0.01 * std::sin(0.4 * x));
    return s;
  });
  return f;
}

}  // namespace lbm_test
