// mrfluid::distributed_cg: the conjugate-gradient solver policy of the mutual dipole moments over
// MPI ranks (distributed_dem, issue 19): conjugate_gradient's iteration (preconditioner diag(C_p),
// the recursive residual confirmed by the true one, the same failure modes) on the owned rows,
// with the search direction's ghost values exchanged before every product A p and the moments'
// after the solve. Its dot products are sums over ranks in another order than the serial fixed
// blocks, so every iterate differs from the serial one at round-off (~1e-16 relative per
// iteration): the moments agree with the serial solve to round-off, not bit for bit, and a run
// with contacts, being chaotic, drifts from the serial one at that rate
// (tests/unit/mpi/test_distributed_dem.cpp bounds it).
//
// Exchange: as distributed_jacobi (mpi/distributed_jacobi.hpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

template <class Exchange>
struct distributed_cg {
  static constexpr const char* name = "conjugate_gradient";
  using params = solver_control;
  params prm{};
  Exchange exchange{};

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> x) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(x);  // mu_r = 1: m = 0 at once
    using vector = Eigen::Matrix<Real, Dim, 1>;
    detail::solve_start st(prm, name, 2);  // CG's residual is not monotone: twice the growth window
    solve_result& res = st.res;
    const auto owned = exchange.owned();
    const std::size_t n = sys.size();
    // the work vectors (r, z = C_p r, the direction p, q = A p), kept between solves
    const std::span<vector> r = detail::solver_scratch<distributed_cg, 0, Dim, Real>(n),
                            z = detail::solver_scratch<distributed_cg, 1, Dim, Real>(n),
                            p = detail::solver_scratch<distributed_cg, 2, Dim, Real>(n),
                            q = detail::solver_scratch<distributed_cg, 3, Dim, Real>(n);
    const double bn = std::sqrt(static_cast<double>(exchange.count())) * static_cast<double>(sys.H0().norm());
    if (!(bn > 0)) {  // b = 0: the solution is m = 0
      for (auto& v : x) v.setZero();
      return res;
    }
    const auto sum = [&](double mine) {
      std::array<double, 1> v{mine};
      exchange.sum(v);
      return v[0];
    };
    const auto true_residual = [&] {  // r = b - A x on the owned rows, |r| / |b|
      sys.apply(x, q);
      double t = 0;
      for (const std::uint32_t i : owned)
        r[i] = sys.H0() - q[i], t += static_cast<double>(r[i].squaredNorm());
      return std::sqrt(sum(t)) / bn;
    };
    const auto restart = [&] {  // p = z = C_p r
      double t = 0;
      for (const std::uint32_t i : owned)
        z[i] = sys.cp(i) * r[i], p[i] = z[i], t += static_cast<double>(r[i].dot(z[i]));
      return sum(t);
    };
    double rel = true_residual();
    res.residual = rel;
    if (rel <= prm.tolerance) return res;
    double rz = restart();
    const auto finish = [&](solver_status s) {
      exchange.ghosts(x);  // the ghosts hold the owners' moments, as after the serial solve
      res.status = s;
      res.residual = rel;
      return res;
    };
    for (int k = 1; k <= prm.max_iterations; ++k) {
      res.iterations = k;
      if (!(rz > 0)) return finish(solver_status::not_positive_definite);
      exchange.ghosts(p);  // A p needs the neighbours' directions
      sys.apply(p, q);
      double pq = 0;
      for (const std::uint32_t i : owned) pq += static_cast<double>(p[i].dot(q[i]));
      pq = sum(pq);
      if (!(pq > 0)) return finish(solver_status::not_positive_definite);
      const Real alpha = static_cast<Real>(rz / pq);
      double rr = 0;
      for (const std::uint32_t i : owned) {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
        rr += static_cast<double>(r[i].squaredNorm());
      }
      rel = std::sqrt(sum(rr)) / bn;
      if (st.monitor.diverging(rel)) return finish(solver_status::diverged);
      if (rel <= prm.tolerance) {
        exchange.ghosts(x);
        rel = true_residual();  // also resets r to the true residual
        if (rel <= prm.tolerance) return finish(solver_status::converged);
        rz = restart();  // from the true residual
        continue;
      }
      double rz_new = 0;
      for (const std::uint32_t i : owned)
        z[i] = sys.cp(i) * r[i], rz_new += static_cast<double>(r[i].dot(z[i]));
      rz_new = sum(rz_new);
      const Real beta = static_cast<Real>(rz_new / rz);
      rz = rz_new;
      for (const std::uint32_t i : owned) p[i] = z[i] + beta * p[i];
    }
    return finish(solver_status::stalled);
  }
};

}  // namespace mrfluid
