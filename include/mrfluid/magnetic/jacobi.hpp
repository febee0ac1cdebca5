// Jacobi (simultaneous update) solver policy for the mutual dipole moments.
//
// Every m_i is replaced at once by C_p,i [H0 + sum_j T_ij m_j^k] from the previous iterate only,
// so the update runs on threads (rows split; the sums over fixed blocks: core/parallel.hpp). It converges
// only when the spectral radius of the coupling diag(C_p) T is below one, which is NOT implied by A being
// positive definite: for 3D spheres at mu_r = 2000 a touching triangular (or square) layer perpendicular to
// the field has an eigenvalue of the coupling below -1 (with a cutoff long enough to see the layer), and
// Jacobi diverges where Gauss-Seidel converges (tests/validation/magnetic/test_solvers.cpp).
//
// Stopping rule and divergence detection: detail::sweep_start (dipole_system.hpp), as Gauss-Seidel.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "mrfluid/core/parallel.hpp"
#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

struct jacobi {
  static constexpr const char* name = "jacobi";
  using params = solver_control;
  params prm{};

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> m) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(m);  // mu_r = 1: m = 0 at once
    using vector = Eigen::Matrix<Real, Dim, 1>;
    detail::sweep_start st(prm, name, sys, std::span<const vector>(m.data(), m.size()));
    const auto next = detail::solver_scratch<jacobi, 0, Dim, Real>(sys.size());
    const auto full = [&] { return static_cast<double>(sys.relative_residual(m)); };
    for (int k = 1;; ++k) {
      // independent rows: on threads, the sums in fixed blocks (the same bits for any thread count)
      const sums<Real> s = ordered_sum<sums<Real>>(
          sys.size(), [&](std::size_t b, std::size_t e) { return update(sys, m.data(), next.data(), b, e); });
      parallel_copy(next, m);
      if (st.ends(k, static_cast<double>(s.du2), static_cast<double>(s.m2), prm, full, full)) return st.res;
    }
  }

 private:
  template <class Real>
  struct sums {
    Real du2 = 0, m2 = 0;  ///< |m^{k+1} - m^k|^2, |m^{k+1}|^2
    sums& operator+=(const sums& o) {
      du2 += o.du2, m2 += o.m2;
      return *this;
    }
  };
  // rows [b, e) of one sweep into `next`
  template <int Dim, class Real>
  static sums<Real> update(const dipole_system<Dim, Real>& sys,
                           const Eigen::Matrix<Real, Dim, 1>* MRFLUID_RESTRICT m,
                           Eigen::Matrix<Real, Dim, 1>* MRFLUID_RESTRICT next, std::size_t b, std::size_t e) {
    sums<Real> t;
    for (std::size_t i = b; i < e; ++i) {
      next[i] = sys.cp(i) * (sys.H0() + sys.secondary_field(i, m));
      t.du2 += (next[i] - m[i]).squaredNorm();
      t.m2 += next[i].squaredNorm();
    }
    return t;
  }
};

}  // namespace mrfluid
