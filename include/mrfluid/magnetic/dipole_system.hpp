// The linear system of the mutual dipole model (seed Eqs. 2.22-2.23) and what its solvers share.
//
//   m_i = C_p,i [H0 + sum_{j != i, r_ij < r_c} T_ij m_j],   T_ij = (3 e e^T - I) / (4 pi r_ij^3),
//
// e the unit vector between i and j (T_ij = T_ji: it is even in e). Dividing row i by C_p,i gives
//   A m = b,   A = diag(1 / C_p,i) - T,   b_i = H0,
// a symmetric system (Dim N x Dim N). For non-overlapping spheres with beta <= 1 it has been
// positive definite in every case checked (so Gauss-Seidel and CG converge); overlapping spheres
// and extreme permeabilities can make it indefinite, which the solvers detect.
//
// Storage: the pair list (each pair once, any order) is expanded once per step into a
// compressed-row (CSR) neighbour table holding, per directed neighbour, its index, the unit vector
// e and s = 1 / (4 pi r^3), so each iteration applies T_ij m = s (3 e (e.m) - m) without
// recomputing distances. Neighbours are found with the minimum image (periodic images;
// core/box.hpp's image_folder) and kept when r < cutoff.
//
// Residual convention, shared by every solver and reported each step: the relative residual
// ||b - A m||_2 / ||b||_2 of the scaled system (a field, relative to sqrt(N) |H0|).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/magnetic/dipole.hpp"

namespace mrfluid {

/// How an iterative moment solve ended.
enum class solver_status {
  converged,              ///< relative residual <= tolerance
  diverged,               ///< the update grew for `growth_window` iterations in a row, blew up, or became NaN
  stalled,                ///< the iteration limit was reached without convergence
  not_positive_definite,  ///< CG met a direction of non-positive curvature (A is not SPD)
};

[[nodiscard]] constexpr const char* to_string(solver_status s) noexcept {
  switch (s) {
    case solver_status::converged:
      return "converged";
    case solver_status::diverged:
      return "diverged";
    case solver_status::stalled:
      return "stalled";
    case solver_status::not_positive_definite:
      return "not positive definite";
  }
  return "?";
}

/// Stopping rule and divergence detection shared by the iterative solvers.
struct solver_control {
  double tolerance = 1e-6;   ///< on the relative residual (seed: 1e-5)
  int max_iterations = 200;  ///< beyond it the solve is reported as stalled
  int growth_window = 4;     ///< this many consecutive growing updates: diverged
  double blowup = 1e4;       ///< an update this many times the smallest seen so far: diverged
};

/// What one solve did.
struct solve_result {
  solver_status status = solver_status::converged;
  int iterations = 0;     ///< sweeps (Gauss-Seidel, Jacobi) or Krylov iterations (CG)
  double residual = 0.0;  ///< final relative residual ||b - A m|| / ||b||
  [[nodiscard]] bool converged() const noexcept { return status == solver_status::converged; }
};

/// How a dipole system will be solved, which decides how it is built (dipole_system::build).
enum class dipole_solve_kind {
  serial_sweep,  ///< index-order Gauss-Seidel: built on the calling thread, whose cache then holds it
  parallel,      ///< Jacobi, CG: built on threads (pair geometry by pair chunks, the table by rows)
  coloured,      ///< coloured Gauss-Seidel: as parallel, and coloured (serially)
};

template <int Dim, class Real = double>
class dipole_system {
 public:
  using vector = Eigen::Matrix<Real, Dim, 1>;
  struct neighbour {
    std::uint32_t j;
    Real s;    ///< 1 / (4 pi r^3)
    vector e;  ///< unit vector between the two centres (sign irrelevant)
  };

  /// Builds the CSR table (and the colouring for dipole_solve_kind::coloured). `cp` holds C_p,i
  /// (non-zero); pairs at or beyond `cutoff` are dropped. With switch_start < 1 the pairs beyond
  /// switch_start * cutoff have s multiplied by the smooth switch S(r) (dipole::smooth_switch).
  /// The table is the same for any thread count and kind: the kept pairs in pair order, each row
  /// in that order.
  void build(std::span<const vector> x, std::span<const Real> cp, const periodic_box<Dim, Real>& box,
             std::span<const index_pair> pairs, Real cutoff, const vector& H0,
             dipole_solve_kind kind = dipole_solve_kind::parallel, Real switch_start = 1) {
    const std::size_t n = x.size();
    H0_ = H0;
    inv_cp_.resize(n);
    cp_.assign(cp.begin(), cp.end());
    // C_p = 0 (mu_r = 1, beta = 0): that particle is not magnetised, m = 0; with every C_p zero the
    // system is inert and the solvers return m = 0 at once (solve_inert) instead of dividing by 0
    inert_ = n > 0;
    for (std::size_t i = 0; i < n; ++i) {
      inv_cp_[i] = cp[i] != Real(0) ? Real(1) / cp[i] : Real(0);
      inert_ = inert_ && cp[i] == Real(0);
    }
    offset_.assign(n + 1, 0);
    const bool serial =
        kind == dipole_solve_kind::serial_sweep || chunk_count(pairs.size(), pairs_per_chunk) <= 1;
    if (serial) {
      keep_and_count_serially(x, box, pairs, cutoff);
    } else {
      keep_pairs(x, box, pairs, cutoff);
    }
    if (switch_start < Real(1)) apply_switch({switch_start * cutoff, cutoff});
    if (serial) {
      fill_serially(n);
    } else {
      fill_table(n);
    }
    kind_ = kind;
    if (coloured()) colour();
  }

  /// A pair kept within the cutoff, with its geometry: e = (x_j - x_i) / r (minimum image).
  struct kept_pair {
    index_pair pr;
    vector e;
    Real s;      ///< 1 / (4 pi r^3), times S(r) when switched (build)
    Real inv_r;  ///< 1 / r
  };
  /// The pairs within the cutoff, each once, with their geometry (reused by the force pass).
  [[nodiscard]] std::span<const kept_pair> kept_pairs() const noexcept { return kept_; }

  [[nodiscard]] std::size_t size() const noexcept { return inv_cp_.size(); }
  /// Every C_p is zero (mu_r = 1, beta = 0): the moments are zero, nothing to solve.
  [[nodiscard]] bool inert() const noexcept { return inert_; }
  [[nodiscard]] std::size_t pairs() const noexcept { return kept_.size(); }
  [[nodiscard]] const vector& H0() const noexcept { return H0_; }
  [[nodiscard]] Real inv_cp(std::size_t i) const noexcept { return inv_cp_[i]; }
  [[nodiscard]] Real cp(std::size_t i) const noexcept { return cp_[i]; }
  [[nodiscard]] std::span<const neighbour> row(std::size_t i) const noexcept {
    return {table_.data() + offset_[i], table_.data() + offset_[i + 1]};
  }

  /// Sum_j T_ij m_j: the secondary field at particle i (Eq. 2.23).
  MRFLUID_ALWAYS_INLINE vector secondary_field(std::size_t i, const vector* MRFLUID_RESTRICT m) const {
    vector h = vector::Zero();
    const neighbour* b = table_.data() + offset_[i];
    const neighbour* e = table_.data() + offset_[i + 1];
    for (const neighbour* k = b; k != e; ++k) {
      const vector& mj = m[k->j];
      h += k->s * (Real(3) * k->e.dot(mj) * k->e - mj);
    }
    return h;
  }

  /// y = A m (scaled system), rows on threads.
  void apply(std::span<const vector> m, std::span<vector> y) const {
    parallel_for(
        size(), [&](std::size_t b, std::size_t e) { apply_rows(m.data(), y.data(), b, e); },
        particles_per_chunk);
  }

  /// ||b||_2 = sqrt(N) |H0|.
  [[nodiscard]] Real rhs_norm() const noexcept { return std::sqrt(static_cast<Real>(size())) * H0_.norm(); }

  /// How build() was told the system will be solved.
  [[nodiscard]] dipole_solve_kind kind() const noexcept { return kind_; }
  /// Whether build() coloured the system (a coloured Gauss-Seidel asks for it).
  [[nodiscard]] bool coloured() const noexcept { return kind_ == dipole_solve_kind::coloured; }
  /// The colours of the Gauss-Seidel ordering: no two neighbours share one, so the rows of a colour
  /// can be updated at once (on threads) and in any order with the same result. A sweep visits
  /// colour 0, 1, ... in turn (a multicolour Gauss-Seidel; the colouring is greedy in index order).
  [[nodiscard]] std::size_t colours() const noexcept {
    return colour_begin_.empty() ? 0 : colour_begin_.size() - 1;
  }
  /// The particles of colour c, in index order.
  [[nodiscard]] std::span<const std::uint32_t> colour_rows(std::size_t c) const noexcept {
    return {order_.data() + colour_begin_[c], order_.data() + colour_begin_[c + 1]};
  }
  [[nodiscard]] std::uint32_t colour(std::size_t i) const noexcept { return colour_[i]; }
  /// The sweeps' fixed blocks of sum_block rows: colour c has blocks [first_block(c), first_block(c + 1)).
  [[nodiscard]] std::size_t first_block(std::size_t c) const noexcept { return block_begin_[c]; }

  /// The relative residual of a Gauss-Seidel iterate from its last update dm = m^k - m^{k-1},
  /// at half the cost of relative_residual: the sweep zeroed row i's residual for the moments it
  /// saw, so what is left is sum_j T_ij dm_j over the neighbours updated after i: j > i in index
  /// order (serial, like that sweep: `r` is scratch of N vectors), of a later colour when built
  /// coloured (rows on threads).
  [[nodiscard]] Real gauss_seidel_residual(std::span<const vector> dm, std::span<vector> r) const {
    Real sum = 0;
    if (coloured()) {
      sum = ordered_sum<Real>(size(), [&](std::size_t b, std::size_t e) {
        Real s = 0;
        for (std::size_t i = b; i < e; ++i) {
          vector ri = vector::Zero();
          for (const neighbour& k : row(i)) {
            if (colour_[k.j] <= colour_[i]) continue;
            const vector& d = dm[k.j];
            ri += k.s * (Real(3) * k.e.dot(d) * k.e - d);
          }
          s += ri.squaredNorm();
        }
        return s;
      });
    } else {
      std::fill(r.begin(), r.end(), vector::Zero());
      for (const kept_pair& k : kept_) {
        const std::uint32_t lo = std::min(k.pr.i, k.pr.j), hi = std::max(k.pr.i, k.pr.j);
        const vector& d = dm[hi];
        r[lo] += k.s * (Real(3) * k.e.dot(d) * k.e - d);
      }
      for (const vector& ri : r) sum += ri.squaredNorm();
    }
    const Real bn = rhs_norm();
    return bn > Real(0) ? std::sqrt(sum) / bn : std::sqrt(sum);
  }

  /// The relative residual ||b - A m|| / ||b|| (0 when b = 0 and m = 0).
  [[nodiscard]] Real relative_residual(std::span<const vector> m) const {
    const Real sum = ordered_sum<Real>(size(), [&](std::size_t b, std::size_t e) {
      Real s = 0;
      for (std::size_t i = b; i < e; ++i)
        s += (H0_ + secondary_field(i, m.data()) - inv_cp_[i] * m[i]).squaredNorm();
      return s;
    });
    const Real bn = rhs_norm();
    return bn > Real(0) ? std::sqrt(sum) / bn : std::sqrt(sum);
  }

 private:
  static constexpr Real inv_four_pi = Real(1) / (Real(4) * std::numbers::pi_v<Real>);

  void apply_rows(const vector* MRFLUID_RESTRICT m, vector* MRFLUID_RESTRICT y, std::size_t b,
                  std::size_t e) const {
    for (std::size_t i = b; i < e; ++i) y[i] = inv_cp_[i] * m[i] - secondary_field(i, m);
  }

  // d = x_j - x_i, r2 = |d|^2 (> 0)
  [[nodiscard]] static kept_pair kept(index_pair pr, const vector& d, Real r2) noexcept {
    const Real inv_r = Real(1) / std::sqrt(r2);
    return {pr, d * inv_r, inv_four_pi * inv_r * inv_r * inv_r, inv_r};
  }

  // One thread: the pairs' geometry and the row counts in one pass (then fill_serially).
  void keep_and_count_serially(std::span<const vector> x, const periodic_box<Dim, Real>& box,
                               std::span<const index_pair> pairs, Real cutoff) {
    const Real cut2 = cutoff * cutoff;
    kept_.clear();
    kept_.reserve(pairs.size());
    const detail::image_folder<Dim, Real> fold(box);  // the pair driver's fast minimum image
    for (const index_pair& pr : pairs) {
      const vector d = fold.minimum_image(x[pr.i], x[pr.j]);
      const Real r2 = d.squaredNorm();
      if (!(r2 < cut2) || r2 == Real(0)) continue;
      kept_.push_back(kept(pr, d, r2));
      ++offset_[pr.i + 1];
      ++offset_[pr.j + 1];
    }
  }

  // The pairs beyond the switch's start weakened by S(r) (the force pass adds the S' term); S = 1
  // exactly inside r_s.
  void apply_switch(const dipole::smooth_switch<Real>& sw) {
    for (kept_pair& k : kept_) k.s *= sw.value(Real(1) / k.inv_r);
  }

  // One thread: the rows, counted by keep_and_count_serially, filled in pair order.
  void fill_serially(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
    table_.resize(offset_[n]);
    fill_.assign(offset_.begin(), offset_.end() - 1);
    for (const auto& k : kept_) {
      table_[fill_[k.pr.i]++] = {k.pr.j, k.s, k.e};
      table_[fill_[k.pr.j]++] = {k.pr.i, k.s, k.e};
    }
  }

  // Threads: kept_ in pair order from pair chunks, each into its own list, joined in chunk order.
  void keep_pairs(std::span<const vector> x, const periodic_box<Dim, Real>& box,
                  std::span<const index_pair> pairs, Real cutoff) {
    const Real cut2 = cutoff * cutoff;
    const detail::image_folder<Dim, Real> fold(box);
    const std::size_t chunks = chunk_count(pairs.size(), pairs_per_chunk);
    chunk_kept_.prepare(chunks);
    parallel_chunks(pairs.size(), chunks, [&](std::size_t c, std::size_t first, std::size_t last) {
      auto& out = chunk_kept_.start(c);
      out.reserve(last - first);
      for (std::size_t k = first; k < last; ++k) {
        const vector d = fold.minimum_image(x[pairs[k].i], x[pairs[k].j]);
        const Real r2 = d.squaredNorm();
        if (r2 < cut2 && r2 != Real(0)) out.push_back(kept(pairs[k], d, r2));
      }
    });
    kept_.clear();
    chunk_kept_.append_to(kept_);
  }

  // The CSR table from kept_: every thread scans kept_ and counts, then fills, the rows it owns
  // (an even split of the particles), so row i lists its pairs in pair order for any team size.
  void fill_table(std::size_t n) {
    const std::size_t threads = chunk_count(n, particles_per_chunk);
    team_rows_.assign(threads + 1, 0);
    fill_.resize(n);
    std::uint32_t* MRFLUID_RESTRICT off = offset_.data();
    parallel_team(threads, [&](const team_member& me) noexcept {
      const std::size_t rb = me.begin(n), re = me.end(n);
      const auto mine = [rb, re](std::uint32_t i) { return i >= rb && i < re; };
      for (const kept_pair& k : kept_) {
        if (mine(k.pr.i)) ++off[k.pr.i + 1];
        if (mine(k.pr.j)) ++off[k.pr.j + 1];
      }
      // this member's rows counted from 0 (off[rb] is the member before's: not read)
      for (std::size_t i = rb + 1; i < re; ++i) off[i + 1] += off[i];
      team_rows_[me.thread() + 1] = re > rb ? off[re] : 0;
      me.barrier();
      std::uint32_t base = 0;
      for (std::size_t t = 0; t <= me.thread(); ++t) base += team_rows_[t];
      if (me.thread() + 1 == me.size())
        table_.resize(base + (re > rb ? off[re] : 0));  // the last knows the total
      for (std::size_t i = rb; i < re; ++i) off[i + 1] += base;
      me.barrier();
      for (std::size_t i = rb; i < re; ++i) fill_[i] = off[i];
      for (const kept_pair& k : kept_) {
        if (mine(k.pr.i)) table_[fill_[k.pr.i]++] = {k.pr.j, k.s, k.e};
        if (mine(k.pr.j)) table_[fill_[k.pr.j]++] = {k.pr.i, k.s, k.e};
      }
    });
  }

  // Greedy colouring in index order (each particle the lowest colour none of its lower-index
  // neighbours has), then the rows grouped by colour, in index order within a colour, and each
  // colour cut into fixed blocks of sum_block rows (the sweeps' partial sums).
  void colour() {
    const auto n = static_cast<std::uint32_t>(size());
    colour_.resize(n);
    stamp_.clear();
    std::uint32_t colours = n > 0 ? 1 : 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      for (const neighbour& k : row(i)) {
        if (k.j >= i) continue;
        const std::uint32_t c = colour_[k.j];
        if (c >= stamp_.size()) stamp_.resize(c + 1, std::numeric_limits<std::uint32_t>::max());
        stamp_[c] = i;
      }
      std::uint32_t c = 0;
      while (c < stamp_.size() && stamp_[c] == i) ++c;
      colour_[i] = c;
      colours = std::max(colours, c + 1);
    }
    colour_begin_.assign(colours + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++colour_begin_[colour_[i] + 1];
    for (std::uint32_t c = 0; c < colours; ++c) colour_begin_[c + 1] += colour_begin_[c];
    order_.resize(n);
    fill_.assign(colour_begin_.begin(), colour_begin_.end() - 1);
    for (std::uint32_t i = 0; i < n; ++i) order_[fill_[colour_[i]]++] = i;
    block_begin_.assign(colours + 1, 0);
    for (std::uint32_t c = 0; c < colours; ++c)
      block_begin_[c + 1] =
          block_begin_[c] + (colour_begin_[c + 1] - colour_begin_[c] + sum_block - 1) / sum_block;
  }

  vector H0_ = vector::Zero();
  std::vector<Real> inv_cp_, cp_;
  bool inert_ = false;
  dipole_solve_kind kind_ = dipole_solve_kind::parallel;
  std::vector<std::uint32_t> offset_, fill_, team_rows_;
  std::vector<neighbour> table_;
  std::vector<kept_pair> kept_;
  chunk_lists<kept_pair> chunk_kept_;
  std::vector<std::uint32_t> colour_, colour_begin_, order_, stamp_;
  std::vector<std::size_t> block_begin_;
};

namespace detail {

/// Watches the size of successive updates and decides divergence (see solver_control).
class divergence_monitor {
 public:
  explicit divergence_monitor(const solver_control& c) : c_(c) {}
  /// Feeds the (scaled) update of one iteration; true when the iteration must stop as diverged.
  bool diverging(double update) {
    if (!std::isfinite(update)) return true;
    // below round-off the update is noise: neither growth nor blow-up counts there
    constexpr double noise = 1e3 * std::numeric_limits<double>::epsilon();
    if (update > noise && update > last_) {
      ++growth_;
    } else {
      growth_ = 0;
    }
    last_ = update;
    if (update > noise) min_ = std::min(min_, update);
    return growth_ >= c_.growth_window || (update > noise && update > c_.blowup * min_);
  }

 private:
  solver_control c_;
  double last_ = std::numeric_limits<double>::infinity();
  double min_ = std::numeric_limits<double>::infinity();
  int growth_ = 0;
};

/// A fixed norm for the divergence monitor: ||m_start||, or ||C_p H0|| when the start is zero.
template <int Dim, class Real>
double start_scale(const dipole_system<Dim, Real>& sys, std::span<const Eigen::Matrix<Real, Dim, 1>> m) {
  double s = 0, t = 0;
  for (std::size_t i = 0; i < sys.size(); ++i) {
    s += static_cast<double>(m[i].squaredNorm());
    t += static_cast<double>((sys.cp(i) * sys.H0()).squaredNorm());
  }
  return s > 0 ? std::sqrt(s) : (t > 0 ? std::sqrt(t) : 1.0);
}

/// Per-thread scratch of N moment vectors for solver `Tag`, slot `Slot`: kept between solves, so
/// a solve allocates nothing once the size has been reached.
template <class Tag, int Slot, int Dim, class Real>
std::span<Eigen::Matrix<Real, Dim, 1>> solver_scratch(std::size_t n) {
  thread_local std::vector<Eigen::Matrix<Real, Dim, 1>> w;
  w.resize(n);
  return w;
}

inline void require_control(const solver_control& c, const char* who) {
  require(c.tolerance > 0 && std::isfinite(c.tolerance), std::string(who) + ".tolerance", c.tolerance,
          "must be positive");
  require(c.max_iterations >= 1, std::string(who) + ".max_iterations", c.max_iterations, "must be >= 1");
  require(c.growth_window >= 2, std::string(who) + ".growth_window", c.growth_window, "must be >= 2");
  require(c.blowup > 1, std::string(who) + ".blowup", c.blowup, "must be > 1");
}

/// What every iterative solve starts with: its control checked (invalid_parameter naming `who`),
/// an empty result, and the divergence monitor, whose growth window is `growth_factor` times the
/// control's (CG: 2, its residual is not monotone).
struct solve_start {
  solve_result res;
  divergence_monitor monitor;
  solve_start(const solver_control& c, const char* who, int growth_factor = 1)
      : monitor(checked(c, who, growth_factor)) {}

 private:
  static solver_control checked(const solver_control& c, const char* who, int growth_factor) {
    require_control(c, who);
    solver_control m = c;
    m.growth_window = growth_factor * c.growth_window;
    return m;
  }
};

/// The start and the stopping rule of the sweep solvers (Gauss-Seidel, Jacobi).
/// The solve of an inert system (every C_p zero, mu_r = 1): m = 0, converged, no iteration.
template <int Dim, class Real>
solve_result solve_inert(std::span<Eigen::Matrix<Real, Dim, 1>> m) {
  for (auto& mi : m) mi.setZero();
  return {solver_status::converged, 0, 0.0};
}

struct sweep_start : solve_start {
  double scale;  ///< the fixed norm of the divergence monitor (start_scale)

  template <int Dim, class Real>
  sweep_start(const solver_control& c, const char* who, const dipole_system<Dim, Real>& sys,
              std::span<const Eigen::Matrix<Real, Dim, 1>> m)
      : solve_start(c, who), scale(start_scale(sys, m)) {}

  /// After sweep k, given the squared update du2 and squared new moments m2: diverged (the
  /// update relative to the fixed start `scale` grows or blows up: the relative update of a
  /// geometrically growing iterate tends to a constant), converged (relative update within the
  /// tolerance and confirm() too), or stalled at the iteration limit. Returns true when the
  /// solve ends, with `res` filled; `full()` is the true relative residual.
  template <class Confirm, class Full>
  bool ends(int k, double du2, double m2, const solver_control& c, Confirm&& confirm, Full&& full) {
    res.iterations = k;
    if (monitor.diverging(std::sqrt(du2) / scale)) {
      res.status = solver_status::diverged;
      res.residual = full();
      return true;
    }
    const double update = m2 > 0 ? std::sqrt(du2 / m2) : 0.0;
    if (update <= c.tolerance) {
      res.residual = confirm();
      if (res.residual <= c.tolerance) return true;
    }
    if (k >= c.max_iterations) {
      res.status = solver_status::stalled;
      res.residual = full();
      return true;
    }
    return false;
  }
};

}  // namespace detail
}  // namespace mrfluid
