// Mutual dipole model (seed Sec. 2.5.2, Eqs. 2.22-2.24): each moment is the response to the
// applied field plus the fields of all other dipoles within the cutoff,
//   m_i = C_p,i [H0 + sum_{j, r_ij < r_c} H_j(m_j, r_ij)],
// a symmetric linear system (dipole_system.hpp) solved every step by the Solver policy
// (gauss_seidel — the seed's choice, Eq. 2.24 —, jacobi or conjugate_gradient), warm-started from
// the moments of the previous step (particles.moment; zero moments start from C_p H0). The
// forces are then those of the fixed model with these moments (dipole.hpp).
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

  /// magnetic, cutoff_radii, cutoff (magnetic_model_params, dipole_forces.hpp) and the failure policy.
  struct params : magnetic_model_params<Dim, Real> {
    on_failure failure = on_failure::fall_back;
  };

  mutual_dipole() { prm_.magnetic.validate(); }
  explicit mutual_dipole(const params& prm, Solver solver = {}) : prm_(prm), solver_(solver) {
    prm_.validate("mutual_dipole");  // mu_r = 1 (beta = 0) is valid: zero moments and forces at once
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
    sys_.build(p.position, cp_, box, pairs, rc, prm_.magnetic.H0, kind);
    for (std::size_t i = 0; i < n; ++i) {
      if (p.moment[i].squaredNorm() == Real(0)) p.moment[i] = cp_[i] * prm_.magnetic.H0;
    }
    start_.assign(p.moment.begin(), p.moment.end());
    geometry_positions_.assign(p.position.begin(), p.position.end());
    geometry_pairs_ = pairs.data();
    geometry_pair_count_ = pairs.size();
    const solve_result res = solver_.solve(sys_, std::span<vector>(p.moment));
    report_ = {};
    report_.iterations = res.iterations;
    report_.residual = res.residual;
    report_.solver = Solver::name;
    if (res.converged()) return report_;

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
      detail::accumulate_dipole_forces(prm_.magnetic.mu_f, p, box, pairs, cutoff(p));
      return;
    }
    const Real three_mu = Real(3) * prm_.magnetic.mu_f;
    const vector* MRFLUID_RESTRICT m = p.moment.data();
    vector* MRFLUID_RESTRICT f = p.force.data();
    const auto kept = sys_.kept_pairs();
    // on threads per pair, added in pair order (ordered_pair_results): the serial bits; serially
    // after a serial sweep, whose thread holds the pairs in its cache (moving them costs more)
    const std::size_t min_chunk =
        sys_.kind() == dipole_solve_kind::serial_sweep ? kept.size() + 1 : pairs_per_chunk;
    ordered_pair_results<vector>(
        kept.size(),
        [&](std::size_t q, vector& fj) MRFLUID_LAMBDA_INLINE {
          // force on j from i (dipole.hpp) with e from i to j; 3 mu / (4 pi r^4) = 3 mu s / r
          const auto& k = kept[q];
          fj = dipole::force_from_unit(three_mu * k.s * k.inv_r, m[k.pr.i], m[k.pr.j], k.e);
          return true;
        },
        [&](std::size_t q, const vector& fj) MRFLUID_LAMBDA_INLINE {
          f[kept[q].pr.j] += fj;
          f[kept[q].pr.i] -= fj;
        },
        min_chunk);
  }

  /// Sum over pairs within r_c of -mu_f m_j . H_i(r_ij) [J] with the current moments.
  [[nodiscard]] Real energy(const particles_type& p, const box_type& box,
                            std::span<const index_pair> pairs) const {
    return detail::dipole_energy(prm_.magnetic.mu_f, p, box, pairs, cutoff(p));
  }

 private:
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
  magnetic_report report_{};
  std::size_t fall_backs_ = 0;
};

}  // namespace mrfluid
