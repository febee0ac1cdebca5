// mrfluid::distributed_jacobi: the Jacobi solver policy of the mutual dipole moments over MPI ranks
// (distributed_dem, issue 19).
//
// Each rank's dipole_system holds its owned particles and its ghosts, with the rows of the owned
// ones complete. A sweep updates the owned rows with the serial jacobi's arithmetic
// (m_i <- C_p,i [H0 + sum_j T_ij m_j], the row in the serial pair order), then the owners send their
// ghosts' new moments to the ranks that hold them. So every iterate equals the serial one bit for
// bit. The sums the stopping rule needs are reduced over ranks in another order than the serial
// fixed blocks: the update and residual norms can differ from the serial ones in the last bits,
// and so, only at a tolerance crossed within round-off, could the sweep the solve stops at. The
// divergence monitor and the stopping rule are the serial ones (detail::sweep_start), fed with the
// reduced values, so every rank stops at the same sweep.
//
// Exchange: exchange.ghosts(m) sends the owned moments to the ranks holding them as ghosts,
// exchange.owned() lists the owned rows, exchange.sum(values) adds a few doubles over the ranks,
// exchange.count() is the particle count of all ranks.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

template <class Exchange>
struct distributed_jacobi {
  static constexpr const char* name = "jacobi";
  using params = solver_control;
  params prm{};
  Exchange exchange{};

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> m) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(m);  // mu_r = 1: m = 0 at once
    using vector = Eigen::Matrix<Real, Dim, 1>;
    const auto owned = exchange.owned();
    detail::sweep_start st(prm, name, sys, std::span<const vector>(m.data(), m.size()));
    {  // detail::start_scale over every rank's particles
      std::array<double, 2> st_sums{0, 0};
      for (const std::uint32_t i : owned) {
        st_sums[0] += static_cast<double>(m[i].squaredNorm());
        st_sums[1] += static_cast<double>((sys.cp(i) * sys.H0()).squaredNorm());
      }
      exchange.sum(st_sums);
      st.scale = st_sums[0] > 0 ? std::sqrt(st_sums[0]) : (st_sums[1] > 0 ? std::sqrt(st_sums[1]) : 1.0);
    }
    const auto next = detail::solver_scratch<distributed_jacobi, 0, Dim, Real>(m.size());
    const auto full = [&] {  // dipole_system::relative_residual over every rank's rows
      std::array<double, 1> sum{0};
      for (const std::uint32_t i : owned)
        sum[0] += static_cast<double>(
            (sys.H0() + sys.secondary_field(i, m.data()) - sys.inv_cp(i) * m[i]).squaredNorm());
      exchange.sum(sum);
      const double bn =
          std::sqrt(static_cast<double>(exchange.count())) * static_cast<double>(sys.H0().norm());
      return bn > 0 ? std::sqrt(sum[0]) / bn : std::sqrt(sum[0]);
    };
    for (int k = 1;; ++k) {
      std::array<double, 2> s{0, 0};  // |m^{k+1} - m^k|^2, |m^{k+1}|^2
      for (const std::uint32_t i : owned) {
        next[i] = sys.cp(i) * (sys.H0() + sys.secondary_field(i, m.data()));
        s[0] += static_cast<double>((next[i] - m[i]).squaredNorm());
        s[1] += static_cast<double>(next[i].squaredNorm());
      }
      for (const std::uint32_t i : owned) m[i] = next[i];
      exchange.ghosts(m);
      exchange.sum(s);
      if (st.ends(k, s[0], s[1], prm, full, full)) return st.res;
    }
  }
};

}  // namespace mrfluid
