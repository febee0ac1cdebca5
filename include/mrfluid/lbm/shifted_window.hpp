// Blocks of a row read one node to the left or right (x - 1 or x + 1) from aligned loads.
//
// The AA pattern's streaming step reads six of D2Q9's nine arrays (ten of D3Q19's nineteen) one
// node off the loop index. Compiled as plain indexing, each of those vector loads straddles two
// cache lines, which on the AVX-512 machine of docs/performance.md made the streaming step much
// slower than the local one. A shifted_window instead loads the aligned block at x (and the one
// beside it) and shifts the pair by one lane in registers (GCC vector extensions; one permute,
// vpermt2pd on AVX-512), carrying the block into the next window: every load is then aligned.
//
// GCC only (generic vectors and __builtin_shuffle): MRFLUID_SHIFTED_WINDOW is 1 there and 0
// elsewhere, where callers keep their plain loop (lattice_fluid does).
#pragma once

#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#include "mrfluid/config.hpp"

namespace mrfluid::detail {

#if defined(__GNUC__) && !defined(__clang__)
#define MRFLUID_SHIFTED_WINDOW 1
#else
#define MRFLUID_SHIFTED_WINDOW 0
#endif

#if MRFLUID_SHIFTED_WINDOW
/// Bytes per block: one vector register of the target (a wider generic vector would be split, and
/// passing it changes the ABI).
#if defined(__AVX512F__)
inline constexpr std::size_t block_bytes = 64;
#elif defined(__AVX__)
inline constexpr std::size_t block_bytes = 32;
#else
inline constexpr std::size_t block_bytes = 16;
#endif
template <class Real>
inline constexpr std::size_t block_lanes = block_bytes / sizeof(Real);

template <class Real>
using block_vector [[gnu::vector_size(block_bytes)]] = Real;
/// A lane number, as wide as a lane (what __builtin_shuffle takes), and a block of them.
template <class Real>
using block_lane =
    std::conditional_t<sizeof(Real) == 8, long long, std::conditional_t<sizeof(Real) == 4, int, void>>;
template <class Real>
using block_mask [[gnu::vector_size(block_bytes)]] = block_lane<Real>;

template <class Real>
MRFLUID_ALWAYS_INLINE block_vector<Real> load_block(const Real* p) noexcept {
  block_vector<Real> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// Lanes First, First + 1, ... of the pair (a, b) (lanes of b numbered from block_lanes).
template <class Real, std::size_t First, std::size_t... I>
MRFLUID_ALWAYS_INLINE block_vector<Real> lanes_from(const block_vector<Real>& a, const block_vector<Real>& b,
                                                    std::index_sequence<I...>) noexcept {
  return __builtin_shuffle(a, b, block_mask<Real>{block_lane<Real>(First + I)...});
}

/// The windows row[x + Shift, x + Shift + lanes) of consecutive blocks x, x + lanes, ... of a row
/// (Shift -1 or +1; an unshifted block is one load_block), every load at a block's own x. first()
/// reads the window at the first block, next() each later one, in order. Reads stay within
/// [x, x + 2 lanes) for Shift +1 and [x - 1, x + lanes) for -1, so nothing outside the caller's
/// nodes is touched; a caller that writes the window back in place may do so after next() has
/// returned it (the values carried to the following window were read before).
template <int Shift, class Real>
struct shifted_window {
  static_assert(Shift == -1 || Shift == 1, "shifted_window: one node to the left or right");
  static constexpr std::size_t lanes = block_lanes<Real>;
  block_vector<Real> carry{};  ///< Shift +1: the block at x; Shift -1: the block at x - lanes

  MRFLUID_ALWAYS_INLINE block_vector<Real> first(const Real* row, std::ptrdiff_t x) noexcept {
    carry = load_block(row + x);
    if constexpr (Shift == 1) {
      return next(row, x);
    } else {
      return load_block(row + x - 1);  // the block before x may be another caller's: not read
    }
  }
  MRFLUID_ALWAYS_INLINE block_vector<Real> next(const Real* row, std::ptrdiff_t x) noexcept {
    if constexpr (Shift == 1) {
      const block_vector<Real> after = load_block(row + x + std::ptrdiff_t(lanes));
      const block_vector<Real> w = lanes_from<Real, 1>(carry, after, std::make_index_sequence<lanes>{});
      carry = after;
      return w;
    } else {
      const block_vector<Real> here = load_block(row + x);
      const block_vector<Real> w =
          lanes_from<Real, lanes - 1>(carry, here, std::make_index_sequence<lanes>{});
      carry = here;
      return w;
    }
  }
};
#endif

/// Whether lattice_fluid's aa_blocks::automatic may choose the blocks: measured faster with 512-bit
/// blocks (AVX-512); with SSE2's 2-lane blocks they were slower (docs/performance.md), and
/// AVX2 was not measured. aa_blocks::always uses them on any GCC target (the tests do).
#if MRFLUID_SHIFTED_WINDOW && defined(__AVX512F__)
inline constexpr bool shifted_window_by_default = true;
#else
inline constexpr bool shifted_window_by_default = false;
#endif

}  // namespace mrfluid::detail
