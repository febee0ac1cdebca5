// The Lattice concept: what a lattice descriptor (D2Q9, D3Q19, ...) must provide.
//
// A lattice is a type that is never instantiated. All its data are constexpr:
//   L::d                          int, the dimension (2 or 3)
//   L::q                          int, the number of discrete velocities
//   L::c                          std::array<std::array<int, d>, q>, the velocities in lattice units
//   L::opposite                   std::array<int, q>, c[opposite[i]] == -c[i]
//   L::template w<T>              std::array<T, q>, the weights, exact (T(1)/T(36), never decimals)
//   L::template cs2<T>            T, the squared lattice speed of sound
// Direction 0 must be the rest velocity. The weights and cs2 are variable templates so that the
// invariants (lattice/invariants.hpp) can be checked exactly, in rational arithmetic, by
// static_assert next to each descriptor.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <type_traits>

namespace mrfluid {

template <class L>
concept Lattice = requires {
  requires std::same_as < std::remove_cv_t<decltype(L::d)>,
  int > ;
  requires std::same_as < std::remove_cv_t<decltype(L::q)>,
  int > ;
  requires L::d == 2 || L::d == 3;
  requires L::q > L::d;
  requires std::same_as < std::remove_cv_t<decltype(L::c)>, std::array < std::array < int,
      static_cast<std::size_t>(L::d)
  >, static_cast<std::size_t>(L::q) >> ;
  requires std::same_as < std::remove_cv_t<decltype(L::opposite)>, std::array < int,
      static_cast<std::size_t>(L::q)
  >> ;
  requires std::same_as < std::remove_cv_t<decltype(L::template w<double>)>, std::array < double,
      static_cast<std::size_t>(L::q)
  >> ;
  requires std::same_as < std::remove_cv_t<decltype(L::template cs2<double>)>,
  double > ;
};

}  // namespace mrfluid
