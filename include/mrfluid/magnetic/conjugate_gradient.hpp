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

#include "mrfluid/core/parallel.hpp"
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
    // every vector loop below runs on threads, its dot product over fixed blocks (ordered_sum);
    // the loops are the kernels at the end, on restrict pointers
    using vector = Eigen::Matrix<Real, Dim, 1>;
    vector *xp = x.data(), *r = w.r.data(), *z = w.z.data(), *p = w.p.data(), *q = w.q.data();
    const vector H0 = sys.H0();
    auto true_residual = [&]() {
      sys.apply(x, w.q);
      const Real s =
          ordered_sum<Real>(n, [&](std::size_t b, std::size_t e) { return minus_norm2(H0, q, r, b, e); });
      return std::sqrt(s) / bn;
    };
    const auto restart = [&] {  // p = z = C_p r
      const Real rz0 = precondition(sys, w);
      parallel_copy(w.z, w.p);
      return rz0;
    };
    Real rel = true_residual();
    res.residual = static_cast<double>(rel);
    if (rel <= Real(prm.tolerance)) return res;
    Real rz = restart();
    for (int k = 1; k <= prm.max_iterations; ++k) {
      res.iterations = k;
      if (!(rz > Real(0))) return fail(res, solver_status::not_positive_definite, rel);
      sys.apply(w.p, w.q);
      const Real pq = ordered_sum<Real>(n, [&](std::size_t b, std::size_t e) { return dot(p, q, b, e); });
      if (!(pq > Real(0))) return fail(res, solver_status::not_positive_definite, rel);
      const Real alpha = rz / pq;
      const Real rr =
          ordered_sum<Real>(n, [&](std::size_t b, std::size_t e) { return step(alpha, p, q, xp, r, b, e); });
      rel = std::sqrt(rr) / bn;
      if (st.monitor.diverging(static_cast<double>(rel))) return fail(res, solver_status::diverged, rel);
      if (rel <= Real(prm.tolerance)) {
        rel = true_residual();  // also resets r to the true residual
        res.residual = static_cast<double>(rel);
        if (rel <= Real(prm.tolerance)) return res;
        rz = restart();  // from the true residual
        continue;
      }
      const Real rz_new = precondition(sys, w);
      const Real beta = rz_new / rz;
      rz = rz_new;
      parallel_for(
          n, [&](std::size_t b, std::size_t e) { next_direction(beta, z, p, b, e); }, particles_per_chunk);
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
    auto *r = w.r.data(), *z = w.z.data();
    return ordered_sum<Real>(sys.size(), [&](std::size_t b, std::size_t e) {
      Real t = 0;
      for (std::size_t i = b; i < e; ++i) {
        z[i] = sys.cp(i) * r[i];
        t += r[i].dot(z[i]);
      }
      return t;
    });
  }
  // The kernels of one CG iteration over items [b, e), each returning its part of a dot product.
  template <class V>
  static auto minus_norm2(const V& H0, const V* MRFLUID_RESTRICT q, V* MRFLUID_RESTRICT r, std::size_t b,
                          std::size_t e) {  // r = b - A x (q = A x), |r|^2
    typename V::Scalar t = 0;
    for (std::size_t i = b; i < e; ++i) {
      r[i] = H0 - q[i];
      t += r[i].squaredNorm();
    }
    return t;
  }
  template <class V>
  static auto dot(const V* MRFLUID_RESTRICT a, const V* MRFLUID_RESTRICT c, std::size_t b, std::size_t e) {
    typename V::Scalar t = 0;
    for (std::size_t i = b; i < e; ++i) t += a[i].dot(c[i]);
    return t;
  }
  template <class V, class Real>
  static Real step(Real alpha, const V* MRFLUID_RESTRICT p, const V* MRFLUID_RESTRICT q,
                   V* MRFLUID_RESTRICT x, V* MRFLUID_RESTRICT r, std::size_t b,
                   std::size_t e) {  // x += alpha p, r -= alpha q, |r|^2
    Real t = 0;
    for (std::size_t i = b; i < e; ++i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      t += r[i].squaredNorm();
    }
    return t;
  }
  template <class V, class Real>
  static void next_direction(Real beta, const V* MRFLUID_RESTRICT z, V* MRFLUID_RESTRICT p, std::size_t b,
                             std::size_t e) {  // p = z + beta p
    for (std::size_t i = b; i < e; ++i) p[i] = z[i] + beta * p[i];
  }
  template <class Real>
  static solve_result fail(solve_result res, solver_status s, Real rel) {
    res.status = s;
    res.residual = static_cast<double>(rel);
    return res;
  }
};

}  // namespace mrfluid
