// Conjugate-gradient (Krylov) solver policy for the mutual dipole moments.
//
// Solves the symmetric system A m = b of dipole_system.hpp (A = diag(1/C_p) - T, b_i = H0) by
// preconditioned CG, matrix-free (A is applied from the CSR neighbour table), with the block-
// diagonal preconditioner diag(C_p) (z = C_p r, the exact inverse of A without coupling), warm-
// started from the moments passed in. Vectors are Eigen fixed-size per-particle vectors.
//
// Stopping rule: the recursively updated residual ||r|| / ||b|| <= tolerance, confirmed with the
// true residual (recomputed from b - A m; on disagreement CG restarts from it). Failure modes, each
// reported, never returned as converged:
//  - p^T A p <= 0 or r^T z <= 0: A (or the preconditioner) is not positive definite;
//  - the residual grows for `growth_window` consecutive iterations, blows up, or is not finite
//    (diverged); CG's residual is not monotone, so growth_window is applied at twice its value;
//  - the iteration limit (stalled).
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

struct conjugate_gradient {
  static constexpr const char* name = "conjugate_gradient";
  using params = solver_control;
  params prm{};

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> x) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(x);  // mu_r = 1: m = 0 at once
    detail::solve_start st(prm, name, 2);  // CG's residual is not monotone: twice the growth window
    solve_result& res = st.res;
    auto& w = workspace<Dim, Real>();
    const std::size_t n = sys.size();
    w.r.resize(n), w.z.resize(n), w.p.resize(n), w.q.resize(n);
    const Real bn = sys.rhs_norm();
    if (!(bn > Real(0))) {  // b = 0: the solution is m = 0
      for (auto& v : x) v.setZero();
      return res;
    }
    auto true_residual = [&]() {
      sys.apply(x, w.q);
      Real s = 0;
      for (std::size_t i = 0; i < n; ++i) {
        w.r[i] = sys.H0() - w.q[i];
        s += w.r[i].squaredNorm();
      }
      return std::sqrt(s) / bn;
    };
    Real rel = true_residual();
    res.residual = static_cast<double>(rel);
    if (rel <= Real(prm.tolerance)) return res;
    Real rz = precondition(sys, w);
    for (std::size_t i = 0; i < n; ++i) w.p[i] = w.z[i];
    for (int k = 1; k <= prm.max_iterations; ++k) {
      res.iterations = k;
      if (!(rz > Real(0))) return fail(res, solver_status::not_positive_definite, rel);
      sys.apply(w.p, w.q);
      Real pq = 0;
      for (std::size_t i = 0; i < n; ++i) pq += w.p[i].dot(w.q[i]);
      if (!(pq > Real(0))) return fail(res, solver_status::not_positive_definite, rel);
      const Real alpha = rz / pq;
      Real rr = 0;
      for (std::size_t i = 0; i < n; ++i) {
        x[i] += alpha * w.p[i];
        w.r[i] -= alpha * w.q[i];
        rr += w.r[i].squaredNorm();
      }
      rel = std::sqrt(rr) / bn;
      if (st.monitor.diverging(static_cast<double>(rel))) return fail(res, solver_status::diverged, rel);
      if (rel <= Real(prm.tolerance)) {
        rel = true_residual();  // also resets r to the true residual
        res.residual = static_cast<double>(rel);
        if (rel <= Real(prm.tolerance)) return res;
        rz = precondition(sys, w);  // restart from the true residual
        for (std::size_t i = 0; i < n; ++i) w.p[i] = w.z[i];
        continue;
      }
      const Real rz_new = precondition(sys, w);
      const Real beta = rz_new / rz;
      rz = rz_new;
      for (std::size_t i = 0; i < n; ++i) w.p[i] = w.z[i] + beta * w.p[i];
    }
    return fail(res, solver_status::stalled, rel);
  }

 private:
  template <int Dim, class Real>
  struct work {
    std::vector<Eigen::Matrix<Real, Dim, 1>> r, z, p, q;
  };
  template <int Dim, class Real>
  static work<Dim, Real>& workspace() {
    thread_local work<Dim, Real> w;
    return w;
  }
  template <int Dim, class Real>
  static Real precondition(const dipole_system<Dim, Real>& sys, work<Dim, Real>& w) {
    Real rz = 0;
    for (std::size_t i = 0; i < sys.size(); ++i) {
      w.z[i] = sys.cp(i) * w.r[i];
      rz += w.r[i].dot(w.z[i]);
    }
    return rz;
  }
  template <class Real>
  static solve_result fail(solve_result res, solver_status s, Real rel) {
    res.status = s;
    res.residual = static_cast<double>(rel);
    return res;
  }
};

}  // namespace mrfluid
