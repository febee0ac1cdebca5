// Jacobi (simultaneous update) solver policy for the mutual dipole moments.
//
// Every m_i is replaced at once by C_p,i [H0 + sum_j T_ij m_j^k] from the previous iterate only,
// so the update parallelises trivially. It converges only when the spectral radius of the
// coupling diag(C_p) T is below one, which is NOT implied by A being positive definite: for 3D
// spheres at mu_r = 2000 a touching triangular (or square) layer perpendicular to the field has an
// eigenvalue of the coupling below -1 (with a cutoff long enough to see the layer), and Jacobi
// diverges where Gauss-Seidel converges (tests/validation/magnetic/test_solvers.cpp).
//
// Stopping rule and divergence detection: detail::sweep_start (dipole_system.hpp), as Gauss-Seidel.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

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
    const vector H0 = sys.H0();
    const auto full = [&] { return static_cast<double>(sys.relative_residual(m)); };
    for (int k = 1;; ++k) {
      Real du2 = 0, m2 = 0;
      const vector* MRFLUID_RESTRICT mm = m.data();
      for (std::size_t i = 0; i < sys.size(); ++i) {  // independent rows: parallel-ready
        next[i] = sys.cp(i) * (H0 + sys.secondary_field(i, mm));
        du2 += (next[i] - mm[i]).squaredNorm();
        m2 += next[i].squaredNorm();
      }
      std::copy(next.begin(), next.end(), m.begin());
      if (st.ends(k, static_cast<double>(du2), static_cast<double>(m2), prm, full, full)) return st.res;
    }
  }
};

}  // namespace mrfluid
