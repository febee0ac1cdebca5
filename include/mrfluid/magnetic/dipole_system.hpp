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

template <int Dim, class Real = double>
class dipole_system {
 public:
  using vector = Eigen::Matrix<Real, Dim, 1>;
  struct neighbour {
    std::uint32_t j;
    Real s;    ///< 1 / (4 pi r^3)
    vector e;  ///< unit vector between the two centres (sign irrelevant)
  };

  /// Builds the CSR table. `cp` holds C_p,i (non-zero); pairs at or beyond `cutoff` are dropped.
  void build(std::span<const vector> x, std::span<const Real> cp, const periodic_box<Dim, Real>& box,
             std::span<const index_pair> pairs, Real cutoff, const vector& H0) {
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
    const Real cut2 = cutoff * cutoff;
    // pass 1: distances once, count per particle
    kept_.clear();
    kept_.reserve(pairs.size());
    const detail::image_folder<Dim, Real> fold(box);  // the pair driver's fast minimum image
    for (const index_pair& pr : pairs) {
      const vector d = fold.minimum_image(x[pr.i], x[pr.j]);
      const Real r2 = d.squaredNorm();
      if (!(r2 < cut2) || r2 == Real(0)) continue;
      const Real inv_r = Real(1) / std::sqrt(r2);
      kept_.push_back({pr, d * inv_r, inv_four_pi * inv_r * inv_r * inv_r, inv_r});
      ++offset_[pr.i + 1];
      ++offset_[pr.j + 1];
    }
    for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
    table_.resize(offset_[n]);
    fill_.assign(offset_.begin(), offset_.end() - 1);
    for (const auto& k : kept_) {
      table_[fill_[k.pr.i]++] = {k.pr.j, k.s, k.e};
      table_[fill_[k.pr.j]++] = {k.pr.i, k.s, k.e};
    }
  }

  /// A pair kept within the cutoff, with its geometry: e = (x_j - x_i) / r (minimum image).
  struct kept_pair {
    index_pair pr;
    vector e;
    Real s;      ///< 1 / (4 pi r^3)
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

  /// y = A m (scaled system).
  void apply(std::span<const vector> m, std::span<vector> y) const {
    for (std::size_t i = 0; i < size(); ++i) y[i] = inv_cp_[i] * m[i] - secondary_field(i, m.data());
  }

  /// ||b||_2 = sqrt(N) |H0|.
  [[nodiscard]] Real rhs_norm() const noexcept { return std::sqrt(static_cast<Real>(size())) * H0_.norm(); }

  /// The relative residual of a Gauss-Seidel iterate from its last update dm = m^k - m^{k-1},
  /// at half the cost of relative_residual: the sweep zeroed row i's residual for the moments it
  /// saw, so what is left is sum_{j > i} T_ij dm_j (the neighbours updated after i). `r` is
  /// scratch of N vectors.
  [[nodiscard]] Real gauss_seidel_residual(std::span<const vector> dm, std::span<vector> r) const {
    std::fill(r.begin(), r.end(), vector::Zero());
    for (const kept_pair& k : kept_) {
      const std::uint32_t lo = std::min(k.pr.i, k.pr.j), hi = std::max(k.pr.i, k.pr.j);
      const vector& d = dm[hi];
      r[lo] += k.s * (Real(3) * k.e.dot(d) * k.e - d);
    }
    Real sum = 0;
    for (const vector& ri : r) sum += ri.squaredNorm();
    const Real bn = rhs_norm();
    return bn > Real(0) ? std::sqrt(sum) / bn : std::sqrt(sum);
  }

  /// The relative residual ||b - A m|| / ||b|| (0 when b = 0 and m = 0).
  [[nodiscard]] Real relative_residual(std::span<const vector> m) const {
    Real sum = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      sum += (H0_ + secondary_field(i, m.data()) - inv_cp_[i] * m[i]).squaredNorm();
    }
    const Real bn = rhs_norm();
    return bn > Real(0) ? std::sqrt(sum) / bn : std::sqrt(sum);
  }

 private:
  static constexpr Real inv_four_pi = Real(1) / (Real(4) * std::numbers::pi_v<Real>);
  vector H0_ = vector::Zero();
  std::vector<Real> inv_cp_, cp_;
  bool inert_ = false;
  std::vector<std::uint32_t> offset_, fill_;
  std::vector<neighbour> table_;
  std::vector<kept_pair> kept_;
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
