// Compile-time loop unrolling over lattice directions.
//
// unroll<N>(f) calls f(std::integral_constant<std::size_t, I>{}) for I = 0..N-1. Inside f the index
// is a constant expression, so velocity components L::c[I][a] fold to 0/±1 and the compiler sees
// straight-line code (gcc does not fully peel loops of more than 16 iterations, e.g. D3Q19).
#pragma once

#include <cstddef>
#include <type_traits>
#include <utility>

#include "mrfluid/config.hpp"

namespace mrfluid {

namespace detail_unroll {
template <class F, std::size_t... I>
MRFLUID_ALWAYS_INLINE constexpr void apply(F& f, std::index_sequence<I...>) {
  (f(std::integral_constant<std::size_t, I>{}), ...);
}
}  // namespace detail_unroll

template <std::size_t N, class F>
MRFLUID_ALWAYS_INLINE constexpr void unroll(F&& f) {
  detail_unroll::apply(f, std::make_index_sequence<N>{});
}

}  // namespace mrfluid
