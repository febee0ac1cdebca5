// Linked-cell neighbour search: every pair of points closer than a given range, in O(N).
//
// The box is divided into cells no smaller than the range along each axis; a point's partners
// lie in its own cell or one of the adjacent ones (3^Dim cells, with the images across periodic
// edges and corners: 8 neighbours in 2D, 26 in 3D). Points are binned by a counting sort
// (cell-sorted order, no linked pointers), then each unordered pair of adjacent cells is visited
// once. Distances are minimum images (across a periodic edge: the cell's shift by a box length,
// see visit_cells), so the result equals the O(N^2) search `brute_force_pairs`
// (tests/unit/dem/test_cell_list.cpp).
//
// Contract
//  - range > 0 and, along every periodic axis, range <= L/2 (checked; beyond it the minimum
//    image is not the only image within range and pairs would be lost).
//  - Along non-periodic axes points may lie outside the box (a particle pressed into a wall):
//    they are binned into the first or last cell, which keeps the search exact.
//  - Output: std::vector<index_pair>, every pair with |minimum_image(x_i, x_j)| < range exactly
//    once, i < j, in cell order (deterministic for a given input). No allocation once the
//    internal arrays and the output have reached their capacity.
//
// The range is a parameter: contact detection uses 2 R_max (plus a Verlet skin), the magnetic
// cutoff r_c = 4R another.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/parallel.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
class cell_list {
 public:
  using box_type = periodic_box<Dim, Real>;
  using vector = typename box_type::vector;
  static constexpr int dimension = Dim;

  /// Throws invalid_parameter when the range is not positive and finite or exceeds half the
  /// box length along a periodic axis.
  cell_list(const box_type& box, Real range) : box_(box) { set_range(range); }

  void set_range(Real range) {
    require(range > Real(0) && std::isfinite(range), "cell_list.range", range, "must be positive and finite");
    for (int a = 0; a < Dim; ++a) {
      if (box_.periodic(a)) {
        require(range <= Real(0.5) * box_.length()[a], "cell_list.range", range,
                "must be at most half the periodic box length along axis " + std::to_string(a) +
                    " (L/2 = " + detail::to_text(Real(0.5) * box_.length()[a]) + ")");
      }
    }
    range_ = range;
  }

  /// Chooses the grid as for `count` points whatever the number searched (0: the number
  /// searched). A search of a subset of points on the whole set's grid lists the subset's pairs
  /// in the whole set's order, as a subsequence (the distributed DEM, mpi/distributed_dem.hpp).
  void set_grid_points(std::size_t count) noexcept { grid_points_ = count; }

  [[nodiscard]] Real range() const noexcept { return range_; }
  [[nodiscard]] const box_type& box() const noexcept { return box_; }
  /// Cells per axis used by the last search.
  [[nodiscard]] const std::array<int, Dim>& cells() const noexcept { return n_; }

  /// Calls f(i, j, d, r2) for every pair with r2 = |d|^2 < range^2, i < j, d = minimum image
  /// x_j - x_i. The building block of find_pairs; usable directly to avoid storing a list.
  template <class F>
  void for_each_pair(std::span<const vector> x, F&& f) {
    bin(x);
    visit_cells(0, total_cells(), x, f);
  }

  /// Writes every pair within range into `pairs` (cleared first), in for_each_pair's order. With
  /// threads each takes a contiguous range of cells and the ranges' pairs are joined in order: the
  /// same list for any thread count.
  void find_pairs(std::span<const vector> x, std::vector<index_pair>& pairs) {
    bin(x);
    const int ncell = total_cells();
    const std::size_t chunks = chunk_count(static_cast<std::size_t>(ncell), cells_per_chunk);
    const auto collect = [&x, this](int first, int last, std::vector<index_pair>& out) {
      pair_writer writer{out};
      visit_cells(first, last, x, writer);
      writer.finish();
    };
    if (chunks <= 1) {
      collect(0, ncell, pairs);
      return;
    }
    chunk_pairs_.prepare(chunks);
    parallel_chunks(static_cast<std::size_t>(ncell), chunks,
                    [&](std::size_t c, std::size_t first, std::size_t last) {
                      collect(static_cast<int>(first), static_cast<int>(last), chunk_pairs_.start(c));
                    });
    std::size_t total = 0;
    for (std::size_t c = 0; c < chunks; ++c) total += chunk_pairs_[c].size();
    pairs.resize(total);
    parallel_chunks(chunks, chunks, [&](std::size_t c, std::size_t, std::size_t) {
      std::size_t at = 0;
      for (std::size_t k = 0; k < c; ++k) at += chunk_pairs_[k].size();
      std::copy(chunk_pairs_[c].begin(), chunk_pairs_[c].end(), pairs.begin() + std::ptrdiff_t(at));
    });
  }

  [[nodiscard]] std::vector<index_pair> find_pairs(std::span<const vector> x) {
    std::vector<index_pair> pairs;
    find_pairs(x, pairs);
    return pairs;
  }

 private:
  /// Cells below which a thread is not worth its start in find_pairs().
  static constexpr std::size_t cells_per_chunk = 256;

  /// The pairs of the cells first .. last - 1 with their neighbours (each unordered pair of cells
  /// once), as f(i, j, d, r2), in cell order.
  ///
  /// With at least three cells along every periodic axis, a neighbour cell across a periodic edge
  /// is one whole box length away, so the image of a partner there is its sorted position plus
  /// that length (the cell's shift): no minimum image per candidate, and the candidates' positions
  /// are read in cell order (bin() keeps them sorted). Within the range that image is the minimum
  /// image (range <= L/2). With fewer cells a neighbour can be reached both ways, and the minimum
  /// image decides.
  template <class F>
  void visit_cells(int first, int last, std::span<const vector> x, F&& f) const {
    if constexpr (std::is_same_v<std::remove_cvref_t<F>, pair_writer>) {
      if (shifted_images_) {
        visit_cells_as<true>(first, last, x, f);
      } else {
        visit_cells_as<false>(first, last, x, f);
      }
    } else {
      pair_caller<std::remove_reference_t<F>> call{f};
      if (shifted_images_) {
        visit_cells_as<true>(first, last, x, call);
      } else {
        visit_cells_as<false>(first, last, x, call);
      }
    }
  }

  // The two sinks of visit_cells_as: it offers every candidate pair with whether it lies within
  // range, after reserve(the candidates of the next pair of cells).
  template <class F>
  struct pair_caller {  // f(i, j, d, r2) for the pairs within range
    F& f;
    void reserve(std::size_t) noexcept {}
    MRFLUID_ALWAYS_INLINE void offer(std::uint32_t i, std::uint32_t j, const vector& d, Real r2,
                                     bool within) {
      if (within) f(i, j, d, r2);
    }
  };
  // find_pairs: every candidate is written and the count advances only for those within range,
  // with no branch to mispredict (about one candidate in eight is kept) and no capacity check
  // per pair.
  struct pair_writer {
    std::vector<index_pair>& out;
    std::size_t n = 0;
    index_pair* at = nullptr;
    void reserve(std::size_t candidates) {
      // grown to what is needed only (the vector's own growth is geometric): once the capacity has
      // reached the largest need, no rebuild allocates
      if (out.size() < n + candidates) out.resize(n + candidates);
      at = out.data();
    }
    MRFLUID_ALWAYS_INLINE void offer(std::uint32_t i, std::uint32_t j, const vector&, Real,
                                     bool within) noexcept {
      at[n] = index_pair{i, j};
      n += within ? 1 : 0;
    }
    void finish() { out.resize(n); }
  };

  template <bool Shifted, class Sink>
  void visit_cells_as(int first, int last, std::span<const vector> x, Sink& sink) const {
    const Real r2max = range_ * range_;
    const detail::image_folder<Dim, Real> fold(box_);
    std::array<int, Dim> c{};
    for (int lin = first; lin < last; ++lin) {
      // coordinates of cell `lin` (axis 0 fastest)
      int rest = lin;
      for (int a = 0; a < Dim; ++a) c[a] = rest % n_[a], rest /= n_[a];
      const std::uint32_t b0 = start_[lin], e0 = start_[lin + 1];
      if (b0 == e0) continue;
      visit_neighbours(c, [&](int other, const vector& shift) {
        if (other < lin) return;  // each unordered pair of cells once
        const std::uint32_t b1 = start_[other], e1 = start_[other + 1];
        sink.reserve(std::size_t(e0 - b0) * std::size_t(e1 - b1));
        for (std::uint32_t s = b0; s < e0; ++s) {
          const std::uint32_t p = order_[s];
          const vector xp = Shifted ? vector(sorted_[s] - shift) : vector::Zero();  // d = sorted_[t] - xp
          for (std::uint32_t t = (other == lin ? s + 1 : b1); t < e1; ++t) {
            const std::uint32_t q = order_[t];
            const std::uint32_t i = p < q ? p : q, j = p < q ? q : p;
            if constexpr (Shifted) {
              const vector d = sorted_[t] - xp;  // x_q + shift - x_p
              const Real r2 = d.squaredNorm();
              sink.offer(i, j, p < q ? d : vector(-d), r2, r2 < r2max);
            } else {
              const vector d = fold.minimum_image(x[i], x[j]);
              const Real r2 = d.squaredNorm();
              sink.offer(i, j, d, r2, r2 < r2max);
            }
          }
        }
      });
    }
  }

  [[nodiscard]] int total_cells() const noexcept {
    int t = 1;
    for (int a = 0; a < Dim; ++a) t *= n_[a];
    return t;
  }

  // Chooses the grid: cells no smaller than the range, at most ~2 cells per point (so a tiny
  // range in a huge box costs no memory), then bins the points by a counting sort.
  void bin(std::span<const vector> x) {
    require(x.size() < std::numeric_limits<std::uint32_t>::max(), "cell_list.size", x.size(),
            "must fit a 32-bit index");
    const std::size_t np = x.size();
    // at most 2^30 cells whatever the point count, so every cell index fits an int
    const double sized_for = static_cast<double>(grid_points_ != 0 ? grid_points_ : np);
    const double cap = std::min(std::max(64.0, 2.0 * sized_for), 1073741824.0);
    std::array<double, Dim> want{};
    double total = 1;
    for (int a = 0; a < Dim; ++a) {
      want[a] = std::max(1.0, std::floor(static_cast<double>(box_.length()[a] / range_)));
      total *= want[a];
    }
    const double shrink = total > cap ? std::pow(total / cap, 1.0 / Dim) : 1.0;
    std::array<double, Dim> cells{};
    for (int a = 0; a < Dim; ++a) cells[a] = std::max(1.0, std::floor(want[a] / shrink));
    // An elongated box (one axis raised to 1 cell by the max above) can leave the product above
    // the cap: shrink the other axes until it is not (before any conversion to int).
    for (int pass = 0; pass < 4 * Dim; ++pass) {
      double product = 1;
      for (int a = 0; a < Dim; ++a) product *= cells[a];
      if (product <= cap) break;
      int free_axes = 0;  // the axes above one cell take the whole reduction
      for (int a = 0; a < Dim; ++a) free_axes += cells[a] > 1.0 ? 1 : 0;
      const double factor = std::pow(cap / product, 1.0 / std::max(free_axes, 1));
      for (int a = 0; a < Dim; ++a) cells[a] = std::max(1.0, std::floor(cells[a] * factor));
      if (pass == 4 * Dim - 1) {
        for (int a = 0; a < Dim; ++a) cells[a] = 1.0;  // cannot happen; one cell is always correct
      }
    }
    for (int a = 0; a < Dim; ++a) {
      n_[a] = static_cast<int>(cells[a]);
      inv_w_[a] = static_cast<Real>(n_[a]) / box_.length()[a];
      build_axis_neighbours(a);
    }
    const int ncell = total_cells();
    start_.assign(static_cast<std::size_t>(ncell) + 1, 0);
    cell_of_.resize(np);
    order_.resize(np);
    for (std::size_t k = 0; k < np; ++k) {
      const int lin = cell_index(x[k]);
      cell_of_[k] = lin;
      ++start_[static_cast<std::size_t>(lin) + 1];
    }
    for (int lin = 0; lin < ncell; ++lin) start_[lin + 1] += start_[lin];
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t k = 0; k < np; ++k) order_[fill_[cell_of_[k]]++] = static_cast<std::uint32_t>(k);
    shifted_images_ = true;
    for (int a = 0; a < Dim; ++a) shifted_images_ = shifted_images_ && (!box_.periodic(a) || n_[a] >= 3);
    if (shifted_images_) {  // else the minimum image of the positions themselves decides
      sorted_.resize(np);
      for (std::size_t s = 0; s < np; ++s) sorted_[s] = box_.wrap(x[order_[s]]);
    }
  }

  [[nodiscard]] int cell_index(const vector& xin) const {
    const vector xw = box_.wrap(xin);
    int lin = 0, stride = 1;
    for (int a = 0; a < Dim; ++a) {
      const Real s = (xw[a] - box_.lower()[a]) * inv_w_[a];
      // clamp: round-off at the upper edge, and points outside a walled axis
      int ca = 0;  // also for NaN (the integrator reports those)
      if (s >= static_cast<Real>(n_[a])) {
        ca = n_[a] - 1;
      } else if (s > Real(0)) {
        ca = std::min(static_cast<int>(s), n_[a] - 1);
      }
      lin += ca * stride;
      stride *= n_[a];
    }
    return lin;
  }

  // For each cell coordinate along axis a: the distinct neighbouring coordinates (itself, the
  // left and right neighbours, wrapped along periodic axes, dropped at walls, deduplicated when
  // the axis has fewer than three cells).
  void build_axis_neighbours(int a) {
    auto& table = axis_nbr_[a];
    table.resize(static_cast<std::size_t>(n_[a]));
    for (int k = 0; k < n_[a]; ++k) {
      auto& e = table[static_cast<std::size_t>(k)];
      e.count = 0;
      for (int off = -1; off <= 1; ++off) {
        int m = k + off;
        Real shift = Real(0);  // the partner's image: its position plus shift along a
        if (box_.periodic(a)) {
          if (m < 0 || m >= n_[a]) shift = (m < 0 ? Real(-1) : Real(1)) * box_.length()[a];
          m = (m % n_[a] + n_[a]) % n_[a];
        } else if (m < 0 || m >= n_[a]) {
          continue;
        }
        bool seen = false;
        for (int u = 0; u < e.count; ++u) seen = seen || e.idx[u] == m;
        if (!seen) e.shift[e.count] = shift, e.idx[e.count++] = m;
      }
    }
  }

  // g(neighbour cell, the shift of its images) for the neighbours of cell c.
  template <class G>
  void visit_neighbours(const std::array<int, Dim>& c, G&& g) const {
    const auto& e0 = axis_nbr_[0][static_cast<std::size_t>(c[0])];
    const auto& e1 = axis_nbr_[1][static_cast<std::size_t>(c[1])];
    vector shift;
    if constexpr (Dim == 2) {
      for (int v = 0; v < e1.count; ++v)
        for (int u = 0; u < e0.count; ++u) {
          shift << e0.shift[u], e1.shift[v];
          g(e0.idx[u] + n_[0] * e1.idx[v], shift);
        }
    } else {
      const auto& e2 = axis_nbr_[Dim - 1][static_cast<std::size_t>(c[Dim - 1])];  // Dim - 1 == 2 here
      for (int w = 0; w < e2.count; ++w)
        for (int v = 0; v < e1.count; ++v)
          for (int u = 0; u < e0.count; ++u) {
            shift << e0.shift[u], e1.shift[v], e2.shift[w];
            g(e0.idx[u] + n_[0] * (e1.idx[v] + n_[1] * e2.idx[w]), shift);
          }
    }
  }

  struct axis_neighbours {
    std::array<int, 3> idx{};
    std::array<Real, 3> shift{};  ///< the box length (-L, 0, +L) a periodic wrap adds to the image
    int count = 0;
  };

  box_type box_;
  Real range_{};
  std::array<int, Dim> n_{};
  std::array<Real, Dim> inv_w_{};
  std::array<std::vector<axis_neighbours>, Dim> axis_nbr_;
  std::vector<std::uint32_t> start_, fill_, order_;
  chunk_lists<index_pair> chunk_pairs_;  ///< find_pairs() with threads: each chunk's pairs
  std::vector<int> cell_of_;
  std::vector<vector> sorted_;   ///< wrapped positions in cell order (shifted images)
  bool shifted_images_ = false;  ///< >= 3 cells along every periodic axis (visit_cells)
  std::size_t grid_points_ = 0;  ///< set_grid_points (0: the points searched)
};

/// The O(N^2) reference: every pair with |minimum_image(x_i, x_j)| < range, i < j, sorted.
template <int Dim, class Real>
[[nodiscard]] std::vector<index_pair> brute_force_pairs(
    const periodic_box<Dim, Real>& box, std::type_identity_t<std::span<const Eigen::Matrix<Real, Dim, 1>>> x,
    std::type_identity_t<Real> range) {
  std::vector<index_pair> pairs;
  const Real r2max = range * range;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      if (box.minimum_image(x[i], x[j]).squaredNorm() < r2max) {
        pairs.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
      }
    }
  }
  return pairs;
}

}  // namespace mrfluid
