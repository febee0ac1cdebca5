// D2Q9: two dimensions, nine velocities (seed Eqs. 3.2 and 3.4).
//
// Direction order follows the seed's Eq. 3.2: 0 rest; 1-4 the axis directions E, N, W, S;
// 5-8 the diagonals NE, NW, SW, SE. Weights 4/9, 1/9, 1/36; c_s^2 = 1/3 (Eq. 3.9, lattice units).
#pragma once

#include <array>

#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/lattice/invariants.hpp"

namespace mrfluid {

struct D2Q9 {
  D2Q9() = delete;
  static constexpr int d = 2;
  static constexpr int q = 9;
  static constexpr std::array<std::array<int, 2>, 9> c{
      {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};
  static constexpr std::array<int, 9> opposite{0, 3, 4, 1, 2, 7, 8, 5, 6};
  template <class T>
  static constexpr std::array<T, 9> w{T(4) / T(9),  T(1) / T(9),  T(1) / T(9),  T(1) / T(9), T(1) / T(9),
                                      T(1) / T(36), T(1) / T(36), T(1) / T(36), T(1) / T(36)};
  template <class T>
  static constexpr T cs2 = T(1) / T(3);
};

static_assert(Lattice<D2Q9>);
static_assert(lattice_invariants::weights_sum_to_one(D2Q9::w<exact_rational>), "D2Q9: weights must sum to 1");
static_assert(lattice_invariants::odd_moments_vanish(D2Q9::c, D2Q9::w<exact_rational>),
              "D2Q9: first and third moments of the weights must vanish");
static_assert(lattice_invariants::second_moment_isotropic(D2Q9::c, D2Q9::w<exact_rational>,
                                                          D2Q9::cs2<exact_rational>),
              "D2Q9: sum w c c must equal cs^2 delta");
static_assert(lattice_invariants::fourth_moment_isotropic(D2Q9::c, D2Q9::w<exact_rational>,
                                                          D2Q9::cs2<exact_rational>),
              "D2Q9: sum w c c c c must equal cs^4 (dd + dd + dd)");
static_assert(lattice_invariants::opposites_are_correct(D2Q9::c, D2Q9::opposite),
              "D2Q9: c[opposite[i]] must equal -c[i]");

}  // namespace mrfluid
