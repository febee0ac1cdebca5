// Gauss-Seidel solver policy for the mutual dipole moments (seed Eq. 2.24).
//
// One sweep visits the particles in index order and replaces m_i by C_p,i [H0 + sum_j T_ij m_j]
// using the moments already updated in this sweep (j < i) and the old ones (j > i). The first
// iterate is the moments passed in: the previous step's (warm start, as in the seed).
//
// Stopping rule: after each sweep the relative update ||m^{k+1} - m^k|| / ||m^{k+1}|| is
// compared with the tolerance; when it is below, the true relative residual ||b - A m|| / ||b||
// is computed and must be below the tolerance too (from the last update, half a pass:
// dipole_system::gauss_seidel_residual; detail::sweep_start::ends). The update sequence feeds
// the divergence monitor (solver_control): consecutive growth or blow-up stops the solve as
// `diverged`, the iteration limit as `stalled`; either is reported, never returned as converged.
// Convergence is guaranteed when A is symmetric positive definite.
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

struct gauss_seidel {
  static constexpr const char* name = "gauss_seidel";
  using params = solver_control;
  params prm{};

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> m) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(m);  // mu_r = 1: m = 0 at once
    using vector = Eigen::Matrix<Real, Dim, 1>;
    detail::sweep_start st(prm, name, sys, std::span<const vector>(m.data(), m.size()));
    const vector H0 = sys.H0();
    const auto dm = detail::solver_scratch<gauss_seidel, 0, Dim, Real>(sys.size());  // the last update
    const auto r = detail::solver_scratch<gauss_seidel, 1, Dim, Real>(sys.size());
    const auto confirm = [&] { return static_cast<double>(sys.gauss_seidel_residual(dm, r)); };
    const auto full = [&] { return static_cast<double>(sys.relative_residual(m)); };
    vector* MRFLUID_RESTRICT mm = m.data();
    for (int k = 1;; ++k) {
      Real du2 = 0, m2 = 0;
      for (std::size_t i = 0; i < sys.size(); ++i) {
        const vector mi = sys.cp(i) * (H0 + sys.secondary_field(i, mm));
        const vector d = mi - mm[i];
        du2 += d.squaredNorm();
        m2 += mi.squaredNorm();
        dm[i] = d;
        mm[i] = mi;
      }
      if (st.ends(k, static_cast<double>(du2), static_cast<double>(m2), prm, confirm, full)) return st.res;
    }
  }
};

}  // namespace mrfluid
