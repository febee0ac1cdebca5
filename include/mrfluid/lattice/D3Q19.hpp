// D3Q19: three dimensions, nineteen velocities.
//
// Direction order: 0 rest; 1-6 the axis directions in opposite pairs (+x, -x, +y, -y, +z, -z);
// 7-18 the twelve face diagonals in opposite pairs. Weights 1/3, 1/18, 1/36; c_s^2 = 1/3.
#pragma once

#include <array>

#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/lattice/invariants.hpp"

namespace mrfluid {

struct D3Q19 {
  D3Q19() = delete;
  static constexpr int d = 3;
  static constexpr int q = 19;
  static constexpr std::array<std::array<int, 3>, 19> c{{{0, 0, 0},
                                                         {1, 0, 0},
                                                         {-1, 0, 0},
                                                         {0, 1, 0},
                                                         {0, -1, 0},
                                                         {0, 0, 1},
                                                         {0, 0, -1},
                                                         {1, 1, 0},
                                                         {-1, -1, 0},
                                                         {1, -1, 0},
                                                         {-1, 1, 0},
                                                         {1, 0, 1},
                                                         {-1, 0, -1},
                                                         {1, 0, -1},
                                                         {-1, 0, 1},
                                                         {0, 1, 1},
                                                         {0, -1, -1},
                                                         {0, 1, -1},
                                                         {0, -1, 1}}};
  static constexpr std::array<int, 19> opposite{0, 2,  1,  4,  3,  6,  5,  8,  7, 10,
                                                9, 12, 11, 14, 13, 16, 15, 18, 17};
  template <class T>
  static constexpr std::array<T, 19> w{T(1) / T(3),  T(1) / T(18), T(1) / T(18), T(1) / T(18), T(1) / T(18),
                                       T(1) / T(18), T(1) / T(18), T(1) / T(36), T(1) / T(36), T(1) / T(36),
                                       T(1) / T(36), T(1) / T(36), T(1) / T(36), T(1) / T(36), T(1) / T(36),
                                       T(1) / T(36), T(1) / T(36), T(1) / T(36), T(1) / T(36)};
  template <class T>
  static constexpr T cs2 = T(1) / T(3);
};

static_assert(Lattice<D3Q19>);
static_assert(lattice_invariants::weights_sum_to_one(D3Q19::w<exact_rational>),
              "D3Q19: weights must sum to 1");
static_assert(lattice_invariants::odd_moments_vanish(D3Q19::c, D3Q19::w<exact_rational>),
              "D3Q19: first and third moments of the weights must vanish");
static_assert(lattice_invariants::second_moment_isotropic(D3Q19::c, D3Q19::w<exact_rational>,
                                                          D3Q19::cs2<exact_rational>),
              "D3Q19: sum w c c must equal cs^2 delta");
static_assert(lattice_invariants::fourth_moment_isotropic(D3Q19::c, D3Q19::w<exact_rational>,
                                                          D3Q19::cs2<exact_rational>),
              "D3Q19: sum w c c c c must equal cs^4 (dd + dd + dd)");
static_assert(lattice_invariants::opposites_are_correct(D3Q19::c, D3Q19::opposite),
              "D3Q19: c[opposite[i]] must equal -c[i]");

}  // namespace mrfluid
