// The hand-written reference kernels of bench/ against a naive D2Q9 BGK (separate stream and
// collide, modulo indexing), so the benchmark's yardstick is not wrong-but-fast.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <tuple>
#include <vector>

#include "reference_lbm.hpp"

namespace ref = mrfluid::bench::reference;

namespace {
constexpr int cx[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
constexpr int cy[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
constexpr double w[9] = {4.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 9, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};

// f[n][i], n = x + nx y.
using naive = std::vector<std::array<double, 9>>;

void naive_collide(naive& f, double omega) {
  for (auto& node : f) {
    double rho = 0, jx = 0, jy = 0;
    for (int i = 0; i < 9; ++i) rho += node[i], jx += node[i] * cx[i], jy += node[i] * cy[i];
    const double ux = jx / rho, uy = jy / rho;
    for (int i = 0; i < 9; ++i) {
      const double cu = cx[i] * ux + cy[i] * uy;
      const double feq = w[i] * rho * (1 + 3 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy));
      node[i] -= omega * (node[i] - feq);
    }
  }
}

void naive_stream(naive& f, int nx, int ny) {
  naive g(f.size());
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      for (int i = 0; i < 9; ++i) {
        const int xs = ((x + cx[i]) % nx + nx) % nx, ys = ((y + cy[i]) % ny + ny) % ny;
        g[static_cast<std::size_t>(xs + nx * ys)][i] = f[static_cast<std::size_t>(x + nx * y)][i];
      }
  f = g;
}

// A non-trivial initial state: equilibrium of a shear wave plus a perturbation of each population.
template <class Real>
ref::d2q9_populations<Real> initial(std::size_t nx, std::size_t ny, std::size_t pad) {
  ref::d2q9_populations<Real> p(nx, ny, pad);
  p.set_equilibrium([&](std::size_t x, std::size_t y) {
    return std::tuple{1.0 + 0.01 * std::sin(0.7 * double(x)),
                      0.05 * std::sin(2 * std::numbers::pi * double(y) / double(ny)),
                      0.03 * std::cos(2 * std::numbers::pi * double(x) / double(nx))};
  });
  for (std::size_t y = 0; y < ny; ++y)
    for (std::size_t x = 0; x < nx; ++x)
      for (int i = 0; i < 9; ++i) p(i, x, y) += Real(1e-3 * std::sin(double(i + 3 * x + 7 * y)));
  return p;
}

template <class Real>
naive to_naive(const ref::d2q9_populations<Real>& p) {
  naive f(p.nx * p.ny);
  for (std::size_t y = 0; y < p.ny; ++y)
    for (std::size_t x = 0; x < p.nx; ++x)
      for (int i = 0; i < 9; ++i) f[x + p.nx * y][static_cast<std::size_t>(i)] = double(p(i, x, y));
  return f;
}

double max_difference(const naive& a, const naive& b) {
  double d = 0;
  for (std::size_t n = 0; n < a.size(); ++n)
    for (int i = 0; i < 9; ++i) d = std::max(d, std::abs(a[n][i] - b[n][i]));
  return d;
}
}  // namespace

TEST_CASE("reference D2Q9 BGK, two-lattice pull, equals naive stream-then-collide") {
  for (const auto& [nx, ny] : {std::pair<int, int>{7, 5}, {3, 3}, {16, 4}}) {
    CAPTURE(nx);
    CAPTURE(ny);
    const double omega = 1.0 / 0.8;
    auto a = initial<double>(std::size_t(nx), std::size_t(ny), 5);
    auto b = a;
    naive f = to_naive(a);
    for (int step = 0; step < 10; ++step) {
      ref::d2q9_bgk_pull(a, b, omega);
      std::swap(a, b);
      naive_stream(f, nx, ny);
      naive_collide(f, omega);
    }
    CHECK(max_difference(to_naive(a), f) < 1e-14);
  }
}

TEST_CASE("reference D2Q9 BGK, AA pattern, equals naive collide-then-stream after each odd step") {
  for (const auto& [nx, ny] : {std::pair<int, int>{7, 5}, {3, 3}, {16, 4}}) {
    CAPTURE(nx);
    CAPTURE(ny);
    const double omega = 1.0 / 0.6;
    auto a = initial<double>(std::size_t(nx), std::size_t(ny), 3);
    naive f = to_naive(a);
    for (int pair = 0; pair < 5; ++pair) {
      ref::d2q9_bgk_aa_even(a, omega);
      ref::d2q9_bgk_aa_odd(a, omega);
      for (int k = 0; k < 2; ++k) naive_collide(f, omega), naive_stream(f, nx, ny);
      CHECK(max_difference(to_naive(a), f) < 1e-14);
    }
  }
}

TEST_CASE("reference kernels conserve mass and momentum; float agrees with double") {
  const std::size_t nx = 12, ny = 9;
  auto d = initial<double>(nx, ny, 8);
  auto d2 = d;
  ref::d2q9_populations<float> s(nx, ny, 8);
  for (std::size_t k = 0; k < d.f.size(); ++k) s.f[k] = float(d.f[k]);
  auto s2 = s;
  const auto totals = [&](const auto& p) {
    std::array<double, 3> t{};
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x)
        for (int i = 0; i < 9; ++i) {
          t[0] += double(p(i, x, y)), t[1] += cx[i] * double(p(i, x, y)), t[2] += cy[i] * double(p(i, x, y));
        }
    return t;
  };
  const auto t0 = totals(d);
  for (int step = 0; step < 20; ++step) {
    ref::d2q9_bgk_pull(d, d2, 1.5);
    std::swap(d, d2);
    ref::d2q9_bgk_pull(s, s2, 1.5f);
    std::swap(s, s2);
  }
  const auto t1 = totals(d);
  for (int k = 0; k < 3; ++k) CHECK(t1[k] == doctest::Approx(t0[k]).epsilon(1e-13));
  double diff = 0;
  for (std::size_t k = 0; k < 9 * nx * ny; ++k) diff = std::max(diff, std::abs(double(s.f[k]) - d.f[k]));
  CHECK(diff < 1e-5);
}

namespace {
// A naive D3Q19 BGK from the direction table: f[n][i], n = x + nx (y + ny z).
using naive19 = std::vector<std::array<double, 19>>;

void naive19_collide(naive19& f, double omega) {
  for (auto& node : f) {
    double rho = 0, j[3] = {0, 0, 0};
    for (int i = 0; i < 19; ++i) {
      rho += node[i];
      for (int a = 0; a < 3; ++a) j[a] += node[i] * ref::d3q19_c[i][a];
    }
    const double u[3] = {j[0] / rho, j[1] / rho, j[2] / rho};
    for (int i = 0; i < 19; ++i)
      node[i] -= omega * (node[i] - ref::d3q19_populations<double>::equilibrium(i, rho, u[0], u[1], u[2]));
  }
}

void naive19_stream(naive19& f, int nx, int ny, int nz) {
  naive19 g(f.size());
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        for (int i = 0; i < 19; ++i) {
          const int xs = (x + ref::d3q19_c[i][0] + nx) % nx, ys = (y + ref::d3q19_c[i][1] + ny) % ny,
                    zs = (z + ref::d3q19_c[i][2] + nz) % nz;
          g[static_cast<std::size_t>(xs + nx * (ys + ny * zs))][i] =
              f[static_cast<std::size_t>(x + nx * (y + ny * z))][i];
        }
  f = g;
}

ref::d3q19_populations<double> initial19(std::size_t nx, std::size_t ny, std::size_t nz) {
  ref::d3q19_populations<double> p(nx, ny, nz);
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x)
        for (int i = 0; i < 19; ++i)
          p(i, x, y, z) = ref::d3q19_populations<double>::equilibrium(
                              i, 1.0 + 0.01 * std::sin(double(x + 2 * z)), 0.04 * std::sin(double(y)),
                              0.03 * std::cos(double(x)), -0.02 * std::sin(double(z + y))) +
                          1e-3 * std::sin(double(i + 3 * x + 5 * y + 7 * z));
  return p;
}

naive19 to_naive19(const ref::d3q19_populations<double>& p) {
  naive19 f(p.nx * p.ny * p.nz);
  for (std::size_t z = 0; z < p.nz; ++z)
    for (std::size_t y = 0; y < p.ny; ++y)
      for (std::size_t x = 0; x < p.nx; ++x)
        for (int i = 0; i < 19; ++i)
          f[x + p.nx * (y + p.ny * z)][static_cast<std::size_t>(i)] = p(i, x, y, z);
  return f;
}

double max_difference19(const naive19& a, const naive19& b) {
  double d = 0;
  for (std::size_t n = 0; n < a.size(); ++n)
    for (int i = 0; i < 19; ++i) d = std::max(d, std::abs(a[n][i] - b[n][i]));
  return d;
}
}  // namespace

TEST_CASE("reference D3Q19 BGK: opposite table, pull and AA pattern equal the naive implementation") {
  for (int i = 0; i < 19; ++i)
    for (int a = 0; a < 3; ++a) CHECK(ref::d3q19_c[ref::d3q19_opposite[i]][a] == -ref::d3q19_c[i][a]);
  const int nx = 6, ny = 4, nz = 3;
  const double omega = 1.0 / 0.7;
  {
    auto a = initial19(nx, ny, nz);
    auto b = a;
    naive19 f = to_naive19(a);
    for (int step = 0; step < 6; ++step) {
      ref::d3q19_bgk_pull(a, b, omega);
      std::swap(a, b);
      naive19_stream(f, nx, ny, nz);
      naive19_collide(f, omega);
    }
    CHECK(max_difference19(to_naive19(a), f) < 1e-14);
  }
  {
    auto a = initial19(nx, ny, nz);
    naive19 f = to_naive19(a);
    for (int pair = 0; pair < 3; ++pair) {
      ref::d3q19_bgk_aa_even(a, omega);
      ref::d3q19_bgk_aa_odd(a, omega);
      for (int k = 0; k < 2; ++k) naive19_collide(f, omega), naive19_stream(f, nx, ny, nz);
      CHECK(max_difference19(to_naive19(a), f) < 1e-14);
    }
  }
}
