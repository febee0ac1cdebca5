// Streaming schemes of mrfluid::lattice_fluid, chosen at compile time.
//
// two_lattice  Pull scheme on two population arrays A, B. Step: for each node x gather
//              f_i(x) = A_i(x - c_i) (or the bounced-back value at a wall), collide, write B_i(x);
//              swap A and B. Simple and obviously correct; memory traffic per node update is
//              2 Q sizeof(Real) plus the write-allocate read of B (~3 Q in practice).
// aa_pattern   In-place AA pattern (Bailey et al., ICPP 2009) on one array A, alternating
//              - a local step: read f_i(x) = A_i(x), collide, write f_i* to A_opp(i)(x);
//              - a streaming step: read f_i(x) = A_opp(i)(x - c_i), collide, write f_i* to A_i(x + c_i).
//              Each node reads and writes exactly the same Q addresses, so there is no write-allocate
//              miss and half the memory of two_lattice. Walls need no ghost layer: a link that would
//              leave the domain reads/writes the node's own slot of the opposite direction.
// Both schemes perform the same arithmetic on the same values: results agree to the last bit.
#pragma once

#include <concepts>
#include <cstddef>

namespace mrfluid {

struct two_lattice {
  static constexpr const char* name = "two_lattice";
};
struct aa_pattern {
  static constexpr const char* name = "aa_pattern";
};

template <class S>
concept StreamingScheme = std::same_as<S, two_lattice> || std::same_as<S, aa_pattern>;

/// Whether the AA streaming step reads its shifted rows through aligned vector blocks
/// (lbm/shifted_window.hpp; D2Q9 with the BGK collision, GCC). The bits are the same either way.
/// automatic: on AVX-512 targets, when the populations take at least aa_block_threshold_bytes, i.e.
/// beyond the caches, where the shifted loads' cache-line splits cost more than the shuffles
/// (docs/performance.md; with SSE2's narrow blocks the shuffles cost more). always: wherever the
/// blocks apply, whatever the size and target; never: the plain loop.
enum class aa_blocks { automatic, always, never };
inline constexpr std::size_t aa_block_threshold_bytes = std::size_t(64) << 20;

}  // namespace mrfluid
