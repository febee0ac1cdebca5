// Taylor-Green vortex on a periodic box: u = -U0 cos(kx x) sin(ky y), v = U0 (kx/ky) sin(kx x) cos(ky y),
// decaying as exp(-nu k^2 t); the kinetic energy decays at the rate 2 nu (kx^2 + ky^2).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "lbm_test_util.hpp"

using namespace lbm_test;

namespace {

/// Kinetic energy sum rho |u|^2 / 2 over the box.
template <class F>
double kinetic_energy(const F& f) {
  const auto m = f.macroscopic();
  double e = 0;
  for (std::size_t n = 0; n < m.rho.size(); ++n) {
    double u2 = 0;
    for (std::size_t a = 0; a < F::D; ++a) u2 += double(m.u[a][n]) * double(m.u[a][n]);
    e += 0.5 * double(m.rho[n]) * u2;
  }
  return e;
}

/// Measured decay rate of the energy between t0 and t1, relative to 2 nu k^2. The vortex lies in
/// the plane of axes (0, b); the extent along the remaining axis (3D) is 1.
template <class F>
double decay_ratio(std::size_t n, std::size_t b, double tau, std::size_t t0, std::size_t t1) {
  typename F::params p;
  p.extent.fill(1);
  p.extent[0] = n;
  p.extent[b] = n;
  p.tau = typename F::real(tau);
  F f(p);
  const double k = 2 * std::numbers::pi / double(n), U0 = 0.01;
  f.initialize([&](const typename F::coordinates& c) {
    const double x = double(c[0]), y = double(c[b]);
    typename F::state s{typename F::real(1), {}};
    s.u[0] = typename F::real(-U0 * std::cos(k * x) * std::sin(k * y));
    s.u[b] = typename F::real(U0 * std::sin(k * x) * std::cos(k * y));
    return s;
  });
  f.run(t0);
  const double e0 = kinetic_energy(f);
  f.run(t1 - t0);
  const double e1 = kinetic_energy(f);
  const double rate = std::log(e0 / e1) / double(t1 - t0);
  const double nu = (tau - 0.5) / 3.0;
  return rate / (2 * nu * 2 * k * k);
}

}  // namespace

// 0.5 % (issue 2). Sources of error: the BGK viscosity error at k h = 2 pi / 64 (O((k h)^2),
// ~0.1 %), compressibility O(Ma^2) with Ma = 0.017, and the acoustic transient of the equilibrium
// initialisation, which the start time t0 = 100 lets decay. Float adds round-off on an energy
// ratio of ~e^-3 (negligible at this level).
TEST_CASE_TEMPLATE("Taylor-Green D2Q9 64^2: energy decay rate 2 nu k^2 within 0.5 %", F, d2_double_pull,
                   d2_double_aa, d2_float_pull, d2_float_aa) {
  for (double tau : {0.6, 0.8}) {
    CAPTURE(tau);
    const double ratio = decay_ratio<F>(64, 1, tau, 100, 900);
    MESSAGE("tau = " << tau << ": measured / analytic decay rate = " << ratio);
    CHECK(std::abs(ratio - 1) < 0.005);
  }
}

TEST_CASE_TEMPLATE("Taylor-Green D3Q19 64^2 (x-y and x-z planes): decay rate within 0.5 %", F, d3_double_pull,
                   d3_double_aa, d3_float_aa) {
  for (std::size_t b : {std::size_t(1), std::size_t(2)}) {
    CAPTURE(b);
    const double ratio = decay_ratio<F>(64, b, 0.8, 100, 900);
    MESSAGE("plane (x, " << (b == 1 ? "y" : "z") << "): measured / analytic decay rate = " << ratio);
    CHECK(std::abs(ratio - 1) < 0.005);
  }
}
