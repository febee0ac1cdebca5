// Lattice descriptors: moment invariants in floating point (double and float) and exactly, and
// proof that the checks detect a wrong weight, a wrong opposite and a lattice lacking isotropy.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>

namespace inv = mrfluid::lattice_invariants;
using mrfluid::exact_rational;

// Floating-point tolerance: a moment is a sum of at most 19 products of exact small integers and
// weights >= 1/36, each rounded once, so the error is below 19 * 2 ulp(1) (~8e-15 in double,
// ~4.5e-6 in float). We use 1e-14 / 5e-6: far below the smallest weight error of interest (1/36).
template <class T>
constexpr T tol() {
  return std::is_same_v<T, float> ? T(5e-6) : T(1e-14);
}

TEST_CASE_TEMPLATE("D2Q9 invariants hold in floating point", T, double, float) {
  using L = mrfluid::D2Q9;
  CHECK(inv::weights_sum_to_one(L::w<T>, tol<T>()));
  CHECK(inv::odd_moments_vanish(L::c, L::w<T>, tol<T>()));
  CHECK(inv::second_moment_isotropic(L::c, L::w<T>, L::cs2<T>, tol<T>()));
  CHECK(inv::fourth_moment_isotropic(L::c, L::w<T>, L::cs2<T>, tol<T>()));
  CHECK(inv::opposites_are_correct(L::c, L::opposite));
}

TEST_CASE_TEMPLATE("D3Q19 invariants hold in floating point", T, double, float) {
  using L = mrfluid::D3Q19;
  CHECK(inv::weights_sum_to_one(L::w<T>, tol<T>()));
  CHECK(inv::odd_moments_vanish(L::c, L::w<T>, tol<T>()));
  CHECK(inv::second_moment_isotropic(L::c, L::w<T>, L::cs2<T>, tol<T>()));
  CHECK(inv::fourth_moment_isotropic(L::c, L::w<T>, L::cs2<T>, tol<T>()));
  CHECK(inv::opposites_are_correct(L::c, L::opposite));
}

TEST_CASE("the invariants hold exactly (rational arithmetic)") {
  CHECK(inv::hold<mrfluid::D2Q9>());
  CHECK(inv::hold<mrfluid::D3Q19>());
}

TEST_CASE("direction 0 is at rest and the velocity sets have the right speeds") {
  int n_axis = 0, n_diag = 0;
  for (const auto& ci : mrfluid::D3Q19::c) {
    const int s = ci[0] * ci[0] + ci[1] * ci[1] + ci[2] * ci[2];
    n_axis += s == 1;
    n_diag += s == 2;
  }
  CHECK(n_axis == 6);
  CHECK(n_diag == 12);
  // Seed Eq. 3.2 order: E, N, W, S, then NE, NW, SW, SE.
  CHECK(mrfluid::D2Q9::c[2] == std::array<int, 2>{0, 1});
  CHECK(mrfluid::D2Q9::c[6] == std::array<int, 2>{-1, 1});
}

TEST_CASE_TEMPLATE("a wrong weight makes the checks fail", T, double, float) {
  // Perturb one diagonal weight by 1 % (0.00028, far above the tolerance) in each lattice.
  auto w2 = mrfluid::D2Q9::w<T>;
  w2[7] *= T(1.01);
  CHECK_FALSE(inv::weights_sum_to_one(w2, tol<T>()));
  CHECK_FALSE(inv::odd_moments_vanish(mrfluid::D2Q9::c, w2, tol<T>()));
  CHECK_FALSE(inv::second_moment_isotropic(mrfluid::D2Q9::c, w2, T(1) / T(3), tol<T>()));

  auto w3 = mrfluid::D3Q19::w<T>;
  w3[12] *= T(1.01);
  CHECK_FALSE(inv::weights_sum_to_one(w3, tol<T>()));
  CHECK_FALSE(inv::fourth_moment_isotropic(mrfluid::D3Q19::c, w3, T(1) / T(3), tol<T>()));

  // Symmetric but wrong split (sum stays 1, odd moments vanish): rest 1/2, axes 1/9, diagonals 1/72.
  // Second-moment isotropy must catch it.
  std::array<T, 9> ws{T(1) / T(2),  T(1) / T(9),  T(1) / T(9),  T(1) / T(9), T(1) / T(9),
                      T(1) / T(72), T(1) / T(72), T(1) / T(72), T(1) / T(72)};
  CHECK(inv::weights_sum_to_one(ws, tol<T>()));
  CHECK(inv::odd_moments_vanish(mrfluid::D2Q9::c, ws, tol<T>()));
  CHECK_FALSE(inv::second_moment_isotropic(mrfluid::D2Q9::c, ws, T(1) / T(3), tol<T>()));
}

TEST_CASE("exact checks catch a wrong weight that floating point could blur") {
  auto w = mrfluid::D3Q19::w<exact_rational>;
  // Off by 1e-9 absolute in one diagonal and compensated in the rest weight: the sum still is 1.
  w[7] = w[7] + exact_rational(1, 1000000000);
  w[0] = w[0] - exact_rational(1, 1000000000);
  CHECK(inv::weights_sum_to_one(w));
  CHECK_FALSE(inv::odd_moments_vanish(mrfluid::D3Q19::c, w));
}

TEST_CASE("a wrong opposite table fails, and D2Q5 fails fourth-order isotropy") {
  auto opp = mrfluid::D2Q9::opposite;
  opp[5] = 6;
  opp[6] = 5;
  CHECK_FALSE(inv::opposites_are_correct(mrfluid::D2Q9::c, opp));

  // D2Q5 (rest 1/3, axes 1/6, cs^2 = 1/3) has isotropic second but not fourth moments.
  const std::array<std::array<int, 2>, 5> c5{{{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}}};
  const std::array<exact_rational, 5> w5{exact_rational(1, 3), exact_rational(1, 6), exact_rational(1, 6),
                                         exact_rational(1, 6), exact_rational(1, 6)};
  CHECK(inv::weights_sum_to_one(w5));
  CHECK(inv::second_moment_isotropic(c5, w5, exact_rational(1, 3)));
  CHECK_FALSE(inv::fourth_moment_isotropic(c5, w5, exact_rational(1, 3)));
}
