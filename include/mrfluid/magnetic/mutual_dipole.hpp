// Mutual dipole model (seed Sec. 2.5.2, Eqs. 2.22-2.24): each moment is the response to the
// applied field plus the fields of all other dipoles within the cutoff,
//   m_i = C_p,i [H0 + sum_{j, r_ij < r_c} H_j(m_j, r_ij)],
// a symmetric linear system (dipole_system.hpp) solved every step by the Solver policy
// (gauss_seidel — the seed's choice, Eq. 2.24 —, jacobi or conjugate_gradient), warm-started from
// the moments of the previous step (particles.moment; zero moments start from C_p H0), or from
// their extrapolation (params.predictor_order). The forces are then those of the fixed model with
// these moments (dipole.hpp). params.switch_start < 1 switches the interaction off smoothly before
// r_c (dipole::smooth_switch), in the moment equations and the forces alike: the moments then
// change smoothly as pairs cross r_c, which is what lets the predictor save sweeps.
//
// Solver failure (diverged, stalled, not positive definite) is never returned as an answer:
//   on_failure::fall_back  (default) the moments are solved again from the warm start by a
//                           sparse direct LU factorisation (Eigen::SparseLU), which needs no
//                           definiteness; the report says fell_back and why. If the matrix is
//                           singular or the direct residual is not small, solver_divergence is thrown.
//   on_failure::throw_error solver_divergence is thrown at once (iterations, residual attached).
// In both cases particles.moment is left at its warm start when throwing.
//
// Satisfies MagneticModel. No magnetic torque is applied: with m_i parallel to the local field
// C_p (H0 + H_i) the torque m_i x B_i vanishes exactly for converged moments.
#pragma once

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mrfluid/concepts/magnetic_model.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/dipole_forces.hpp"
#include "mrfluid/magnetic/dipole_system.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/magnetic_properties.hpp"

namespace mrfluid {

enum class on_failure { fall_back, throw_error };

template <int Dim, class Real = double, class Solver = gauss_seidel>
class mutual_dipole {
 public:
  static constexpr int dimension = Dim;
  using real = Real;
  using solver_type = Solver;
  using particles_type = particle_set<Dim, Real>;
  using box_type = periodic_box<Dim, Real>;
  using vector = Eigen::Matrix<Real, Dim, 1>;

  /// magnetic, cutoff_radii, cutoff (magnetic_model_params, dipole_forces.hpp), the failure policy,
  /// the smooth switch and the warm start's predictor:
  ///   switch_start    pairs between switch_start * r_c and r_c are switched off smoothly, in the
  ///                   moment equations and the forces alike (dipole::smooth_switch); 1 (default):
  ///                   the seed's sharp cutoff.
  ///   predictor_order the warm start: 0 (default) the previous step's moments (the seed's); k = 1..3
  ///                   the polynomial through the last k + 1 solutions, extrapolated one step
  ///                   (2 m_n - m_n-1; 3 m_n - 3 m_n-1 + m_n-2; 4 m_n - 6 m_n-1 + 4 m_n-2 - m_n-3).
  ///                   It pays only when the moments change smoothly, i.e. with a switch: a sharp
  ///                   cutoff's jumps make it worse (docs/performance.md). The converged moments are
  ///                   the same to the tolerance either way.
  struct params : magnetic_model_params<Dim, Real> {
    on_failure failure = on_failure::fall_back;
    Real switch_start = 1;
    int predictor_order = 0;
  };

  mutual_dipole() { prm_.magnetic.validate(); }
  explicit mutual_dipole(const params& prm, Solver solver = {}) : prm_(prm), solver_(solver) {
    prm_.validate("mutual_dipole");  // mu_r = 1 (beta = 0) is valid: zero moments and forces at once
    detail::require_switch_start("mutual_dipole", prm_.switch_start);
    require(prm_.predictor_order >= 0 && prm_.predictor_order <= max_predictor_order,
            "mutual_dipole.predictor_order", prm_.predictor_order,
            "must be 0 (the previous step's moments) to 3 (cubic extrapolation)");
  }

  [[nodiscard]] const params& parameters() const noexcept { return prm_; }
  [[nodiscard]] Solver& solver() noexcept { return solver_; }
  [[nodiscard]] const magnetic_report& last_report() const noexcept { return report_; }
  /// The system of the last update (its CSR neighbour table, for diagnostics and tests).
  [[nodiscard]] const dipole_system<Dim, Real>& system() const noexcept { return sys_; }
  /// How many updates needed the fall-back solver so far.
  [[nodiscard]] std::size_t fall_backs() const noexcept { return fall_backs_; }

  [[nodiscard]] Real cutoff(const particles_type& p) const { return prm_.cutoff_for(p); }

  /// Solves the mutual moments into p.moment (warm start: the moments found there).
  magnetic_report update_moments(particles_type& p, const box_type& box, std::span<const index_pair> pairs) {
    const Real rc = cutoff(p);
    detail::require_cutoff_fits(box, rc);
    const std::size_t n = p.size();
    cp_.resize(n);
    for (std::size_t i = 0; i < n; ++i) cp_[i] = prm_.magnetic.C_p(p.radius[i]);
    auto kind = dipole_solve_kind::parallel;  // Gauss-Seidel says which it needs (serial or coloured)
    if constexpr (requires { solver_.solve_kind(); }) kind = solver_.solve_kind();
    sys_.build(p.position, cp_, box, pairs, rc, prm_.magnetic.H0, kind, prm_.switch_start);
    for (std::size_t i = 0; i < n; ++i) {
      if (p.moment[i].squaredNorm() == Real(0)) p.moment[i] = cp_[i] * prm_.magnetic.H0;
    }
    start_.assign(p.moment.begin(), p.moment.end());
    if (prm_.predictor_order > 0) predict(p.moment);
    geometry_positions_.assign(p.position.begin(), p.position.end());
    geometry_pairs_ = pairs.data();
    geometry_pair_count_ = pairs.size();
    const solve_result res = solver_.solve(sys_, std::span<vector>(p.moment));
    report_ = {};
    report_.iterations = res.iterations;
    report_.residual = res.residual;
    report_.solver = Solver::name;
    if (res.converged()) {
      if (prm_.predictor_order > 0) remember(p.moment);
      return report_;
    }

    std::copy(start_.begin(), start_.end(), p.moment.begin());
    const std::string what = std::string("mutual_dipole: ") + Solver::name + " " + to_string(res.status) +
                             " after " + std::to_string(res.iterations) + " iterations (relative residual " +
                             detail::to_text(res.residual) + ")";
    if (prm_.failure == on_failure::throw_error) throw solver_divergence(what, res.iterations, res.residual);
    const double direct = solve_direct(p);
    if (!(direct <= std::max(solver_.prm.tolerance, 1e-8))) {
      std::copy(start_.begin(), start_.end(), p.moment.begin());
      throw solver_divergence(
          what + "; the sparse LU fall-back failed too (relative residual " + detail::to_text(direct) + ")",
          res.iterations, res.residual);
    }
    ++fall_backs_;
    if (prm_.predictor_order > 0) remember(p.moment);
    report_.residual = direct;
    report_.fell_back = true;
    report_.solver = "sparse_lu";
    report_.failure = to_string(res.status);
    return report_;
  }

  /// Adds the pair forces to p.force. Right after update_moments with the same pairs and
  /// unchanged positions (the normal sequence of a step) the pair geometry of the moment solve is
  /// reused (no second minimum-image pass); otherwise the generic pair loop runs.
  void accumulate_forces(particles_type& p, const box_type& box, std::span<const index_pair> pairs) const {
    if (!geometry_current(p, pairs)) {
      detail::accumulate_dipole_forces(prm_.magnetic.mu_f, p, box, pairs, cutoff(p), prm_.switch_start);
      return;
    }
    if (prm_.switch_start < Real(1)) {
      const Real rc = cutoff(p);
      forces_from_kept<true>(p, {prm_.switch_start * rc, rc});
    } else {
      forces_from_kept<false>(p, {Real(0), Real(1)});  // (the switch is not read)
    }
  }

  /// Sum over pairs within r_c of -mu_f m_j . H_i(r_ij) [J] with the current moments.
  [[nodiscard]] Real energy(const particles_type& p, const box_type& box,
                            std::span<const index_pair> pairs) const {
    return detail::dipole_energy(prm_.magnetic.mu_f, p, box, pairs, cutoff(p), prm_.switch_start);
  }

  /// Checkpoint hooks (magnetic_interaction calls them): the predictor's history, so a restart
  /// makes the same warm starts bit for bit. Nothing is written without a predictor.
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    if (prm_.predictor_order == 0) return;
    w.add_scalar(prefix + "predictor.chain", static_cast<std::uint8_t>(chain_));
    w.add(prefix + "predictor.last", last_);
    for (int k = 0; k < chain_; ++k) w.add(prefix + "predictor.history" + std::to_string(k), history_[k]);
  }
  /// Restores what save() wrote (a checkpoint without it starts the predictor afresh); checked
  /// before anything changes: invalid_parameter names the entry.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    if (!r.has(prefix + "predictor.chain")) {
      chain_ = 0;
      last_.clear();
      return;
    }
    const auto chain = r.template scalar<std::uint8_t>(prefix + "predictor.chain");
    require(chain <= max_predictor_order, prefix + "predictor.chain", int(chain), "must be 0 to 3");
    std::vector<vector> last;
    std::array<std::vector<vector>, max_predictor_order> history;
    r.read(prefix + "predictor.last", last);
    for (int k = 0; k < int(chain); ++k) {
      r.read(prefix + "predictor.history" + std::to_string(k), history[k]);
      require(history[k].size() == last.size(), prefix + "predictor.history" + std::to_string(k) + " (count)",
              history[k].size(),
              "must hold as many moments as predictor.last (" + std::to_string(last.size()) + ")");
    }
    chain_ = int(chain);
    last_ = std::move(last);
    history_ = std::move(history);
  }

 private:
  static constexpr int max_predictor_order = 3;

  // The pair forces over the moment solve's pair geometry, on threads per pair, added in pair order
  // (ordered_pair_results: the serial bits); serially after a serial sweep, whose thread holds the
  // pairs in its cache (moving them costs more). Switched: s holds S / (4 pi r^3) (dipole_system),
  // so the pass adds -S' U e beyond r_s (dipole::smooth_switch).
  template <bool Switched>
  void forces_from_kept(particles_type& p, const dipole::smooth_switch<Real>& sw) const {
    const Real three_mu = Real(3) * prm_.magnetic.mu_f, mu = prm_.magnetic.mu_f;
    const vector* MRFLUID_RESTRICT m = p.moment.data();
    vector* MRFLUID_RESTRICT f = p.force.data();
    const auto kept = sys_.kept_pairs();
    const std::size_t min_chunk =
        sys_.kind() == dipole_solve_kind::serial_sweep ? kept.size() + 1 : pairs_per_chunk;
    ordered_pair_results<vector>(
        kept.size(),
        [&](std::size_t q, vector& fj) MRFLUID_LAMBDA_INLINE {
          // force on j from i (dipole.hpp) with e from i to j; 3 mu / (4 pi r^4) = 3 mu s / r
          const auto& k = kept[q];
          fj = dipole::force_from_unit(three_mu * k.s * k.inv_r, m[k.pr.i], m[k.pr.j], k.e);
          if constexpr (Switched) {  // - S' U e, U = -mu / (4 pi r^3) [3 (m_i.e)(m_j.e) - m_i.m_j]; S' = 0
                                     // inside r_s
            const Real s0 = dipole::inv_four_pi<Real> * k.inv_r * k.inv_r * k.inv_r;
            const Real u =
                -mu * s0 * (Real(3) * m[k.pr.i].dot(k.e) * m[k.pr.j].dot(k.e) - m[k.pr.i].dot(m[k.pr.j]));
            fj -= (sw.slope(Real(1) / k.inv_r) * u) * k.e;
          }
          return true;
        },
        [&](std::size_t q, const vector& fj) MRFLUID_LAMBDA_INLINE {
          f[kept[q].pr.j] += fj;
          f[kept[q].pr.i] -= fj;
        },
        min_chunk);
  }

  // The warm start extrapolated from the last solutions (params.predictor_order), when the moments
  // found are the last solution this model returned; otherwise (a first step, moments set from
  // outside, another particle count) the history starts afresh from them.
  void predict(std::vector<vector>& m) {
    if (last_.size() != m.size() || !std::equal(m.begin(), m.end(), last_.begin())) {
      chain_ = 0;
      last_.clear();
      return;
    }
    const auto& h = history_;
    const std::size_t n = m.size();
    switch (std::min(prm_.predictor_order, chain_)) {  // the order once, not per particle
      case 1:
        for (std::size_t i = 0; i < n; ++i) m[i] = Real(2) * m[i] - h[0][i];
        break;
      case 2:
        for (std::size_t i = 0; i < n; ++i) m[i] = Real(3) * (m[i] - h[0][i]) + h[1][i];
        break;
      case 3:
        for (std::size_t i = 0; i < n; ++i) m[i] = Real(4) * (m[i] + h[1][i]) - Real(6) * h[0][i] - h[2][i];
        break;
      default:
        break;
    }
  }
  // The new solution joins the history (the oldest drops out).
  void remember(const std::vector<vector>& m) {
    if (last_.size() == m.size()) {
      std::rotate(history_.begin(), history_.end() - 1, history_.end());  // the oldest buffer to the front
      std::swap(history_[0], last_);
      chain_ = std::min(chain_ + 1, max_predictor_order);
    } else {
      chain_ = 0;
    }
    last_.assign(m.begin(), m.end());
  }

  // Direct solve of A m = b (scaled system) by sparse LU; returns the relative residual or inf.
  double solve_direct(particles_type& p) {
    const std::size_t n = sys_.size();
    const auto N = static_cast<Eigen::Index>(n * Dim);
    std::vector<Eigen::Triplet<Real>> t;
    t.reserve(n * Dim + 2 * sys_.pairs() * Dim * Dim);
    for (std::size_t i = 0; i < n; ++i) {
      const auto bi = static_cast<Eigen::Index>(i * Dim);
      for (int a = 0; a < Dim; ++a) t.emplace_back(bi + a, bi + a, sys_.inv_cp(i));
      for (const auto& k : sys_.row(i)) {
        const auto bj = static_cast<Eigen::Index>(k.j * Dim);
        for (int a = 0; a < Dim; ++a)
          for (int b = 0; b < Dim; ++b)
            t.emplace_back(bi + a, bj + b, -k.s * (Real(3) * k.e[a] * k.e[b] - (a == b ? Real(1) : Real(0))));
      }
    }
    Eigen::SparseMatrix<Real> A(N, N);
    A.setFromTriplets(t.begin(), t.end());
    Eigen::Matrix<Real, Eigen::Dynamic, 1> b(N);
    for (std::size_t i = 0; i < n; ++i)
      b.template segment<Dim>(static_cast<Eigen::Index>(i * Dim)) = sys_.H0();
    Eigen::SparseLU<Eigen::SparseMatrix<Real>> lu;
    lu.compute(A);
    if (lu.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    const Eigen::Matrix<Real, Eigen::Dynamic, 1> m = lu.solve(b);
    if (lu.info() != Eigen::Success || !m.allFinite()) return std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      p.moment[i] = m.template segment<Dim>(static_cast<Eigen::Index>(i * Dim));
    return static_cast<double>(sys_.relative_residual(p.moment));
  }

  [[nodiscard]] bool geometry_current(const particles_type& p, std::span<const index_pair> pairs) const {
    return pairs.data() == geometry_pairs_ && pairs.size() == geometry_pair_count_ &&
           p.size() == geometry_positions_.size() && sys_.size() == p.size() &&
           std::equal(p.position.begin(), p.position.end(), geometry_positions_.begin());
  }

  params prm_{};
  Solver solver_{};
  std::vector<vector> geometry_positions_;
  const index_pair* geometry_pairs_ = nullptr;
  std::size_t geometry_pair_count_ = 0;
  dipole_system<Dim, Real> sys_;
  std::vector<Real> cp_;
  std::vector<vector> start_;
  std::vector<vector> last_;                                      // the last solution (predictor)
  std::array<std::vector<vector>, max_predictor_order> history_;  // the ones before, newest first
  int chain_ = 0;                                                 // how many of history_ are valid
  magnetic_report report_{};
  std::size_t fall_backs_ = 0;
};

}  // namespace mrfluid
