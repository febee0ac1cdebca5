// mrfluid::block_split: a Cartesian split of a lattice of extent n over P ranks (issue 19's
// decomposition), without MPI: which ranks there are per axis, and each block's extent and offset.
//
// The rank grid d (d_0 d_1 [d_2] = P) is the factorisation of P that moves the fewest populations
// per step: a block face normal to axis a (d_a > 1, or periodic with a neighbour) sends the
// populations that cross it, about prod_{b != a} n_b / d_b nodes' worth on each side, so the grid
// minimising sum_a [d_a > 1] prod_{b != a} n_b / d_b is taken (ties: the earlier axes split
// less, so that rows along x stay long). A factorisation with more ranks than nodes along an axis
// is never taken. Blocks along an axis differ by at most one node: the first n_a % d_a blocks
// hold one more.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

template <int D>
struct block_split {
  static_assert(D == 2 || D == 3, "mrfluid::block_split: 2D or 3D");
  using extent_type = std::array<std::size_t, D>;

  extent_type global{};  ///< the whole lattice
  extent_type ranks{};   ///< ranks along each axis (their product is the rank count)

  /// The split with the smallest halo of the factorisations of `rank_count` (file comment).
  /// Refused (invalid_parameter) when no factorisation fits (more ranks than nodes).
  [[nodiscard]] static block_split best(const extent_type& n, std::size_t rank_count) {
    require(rank_count >= 1, "rank_count", rank_count, "at least one rank");
    for (std::size_t a = 0; a < D; ++a)
      require(n[a] >= 1, "extent", n[a], "at least one node along every axis");
    block_split best_split{n, {}};
    double best_cost = std::numeric_limits<double>::infinity();
    extent_type d{};
    const auto consider = [&] {
      double cost = 0;
      for (std::size_t a = 0; a < D; ++a) {
        if (d[a] > n[a]) return;
        if (d[a] == 1) continue;
        double face = 1;
        for (std::size_t b = 0; b < D; ++b)
          if (b != a) face *= double(n[b]) / double(d[b]);
        cost += face;
      }
      // strictly better only: the enumeration below meets grids that split x less first
      if (cost < best_cost) best_cost = cost, best_split.ranks = d;
    };
    for (std::size_t d0 = 1; d0 <= rank_count; ++d0) {
      if (rank_count % d0 != 0) continue;
      d[0] = d0;
      const std::size_t rest = rank_count / d0;
      if constexpr (D == 2) {
        d[1] = rest;
        consider();
      } else {
        for (std::size_t d1 = 1; d1 <= rest; ++d1) {
          if (rest % d1 != 0) continue;
          d[1] = d1, d[2] = rest / d1;
          consider();
        }
      }
    }
    if (best_cost == std::numeric_limits<double>::infinity())
      throw_invalid("rank_count", rank_count,
                    "more ranks than the lattice can be split into (at least one node per block and axis)");
    return best_split;
  }

  /// A given rank grid (e.g. from the command line), checked against the extent.
  [[nodiscard]] static block_split with_ranks(const extent_type& n, const extent_type& d) {
    for (std::size_t a = 0; a < D; ++a) {
      require(n[a] >= 1, "extent", n[a], "at least one node along every axis");
      require(d[a] >= 1 && d[a] <= n[a], "ranks along axis " + std::to_string(a), d[a],
              "must lie in [1, nodes along that axis]");
    }
    return {n, d};
  }

  [[nodiscard]] std::size_t rank_count() const noexcept {
    std::size_t p = 1;
    for (std::size_t a = 0; a < D; ++a) p *= ranks[a];
    return p;
  }
  /// Nodes of block `coord` along axis a.
  [[nodiscard]] std::size_t extent(std::size_t a, std::size_t coord) const noexcept {
    return global[a] / ranks[a] + (coord < global[a] % ranks[a] ? 1 : 0);
  }
  /// The first global node of block `coord` along axis a.
  [[nodiscard]] std::size_t offset(std::size_t a, std::size_t coord) const noexcept {
    const std::size_t base = global[a] / ranks[a], extra = global[a] % ranks[a];
    return coord * base + (coord < extra ? coord : extra);
  }
  /// The block coordinate along axis a holding global node x.
  [[nodiscard]] std::size_t owner(std::size_t a, std::size_t x) const noexcept {
    const std::size_t base = global[a] / ranks[a], extra = global[a] % ranks[a];
    const std::size_t big = extra * (base + 1);  // nodes in the larger blocks
    return x < big ? x / (base + 1) : extra + (x - big) / base;
  }
};

}  // namespace mrfluid
