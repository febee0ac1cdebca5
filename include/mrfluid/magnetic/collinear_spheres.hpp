// The exact magnetostatic solution for N identical, linearly magnetizable spheres whose centres
// lie on one line (a chain), in a uniform field at any angle to the line: the two-sphere method
// of two_sphere.hpp without the mirror reduction. Every sphere's exterior potential is expanded
// in Legendre multipoles of order m = 0 (axial field part) and m = 1 (transverse part); the other
// spheres' multipoles are re-expanded about its centre with the coaxial translation coefficients
//     source at +D along the axis:  (-1)^(n-m) (n+k)! / ((n-m)! (k+m)!) (a/D)^(n+k+1)
//     source at -D:                 (-1)^(k-m) (n+k)! / ((n-m)! (k+m)!) (a/D)^(n+k+1)
// and the boundary conditions A_k = -alpha_k C_k give one dense (N L) x (N L) system per order.
// The reference for the many-body error of the pairwise models (tests/validation/magnetic/test_many_body.cpp,
// docs/two_sphere.md). Only collinear configurations: a general cluster needs the full
// (rotated) translation operators and is not implemented.
//
// Units: lengths in a, field in H0, forces in mu_f H0^2 a^2, moments in m0 = 4 pi beta a^3 H0.
// Axis e_z, field H0 (sin psi, 0, cos psi). The force on sphere i is
//     F_i = (cos^2 psi fz_par_i + sin^2 psi fz_perp_i) e_z + sin psi cos psi fx_i e_x,
// and its moment m0 (cos psi m_par_i e_z + sin psi m_perp_i e_x).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/magnetic/two_sphere.hpp"

namespace mrfluid {

/// The collinear N-sphere solution (see the header comment for units).
struct collinear_result {
  std::vector<double> fz_par;   ///< axial force on sphere i, axial field of unit strength
  std::vector<double> fz_perp;  ///< axial force on sphere i, transverse field of unit strength
  std::vector<double> fx;       ///< transverse force on sphere i per sin(psi) cos(psi)
  std::vector<double> m_par;    ///< axial moment of sphere i / m0
  std::vector<double> m_perp;   ///< transverse moment of sphere i / m0
  int multipoles = 0;           ///< L used
  double change = 0;            ///< largest relative change between the last two L

  /// Force on sphere i [mu_f H0^2 a^2] for the field at angle psi to the axis (x, z components).
  [[nodiscard]] Eigen::Vector3d force(std::size_t i, double psi) const {
    const double c = std::cos(psi), s = std::sin(psi);
    return {s * c * fx[i], 0.0, c * c * fz_par[i] + s * s * fz_perp[i]};
  }
};

/// Exact solver for identical spheres with collinear centres.
class collinear_sphere_solver {
 public:
  using params = two_sphere_params;

  explicit collinear_sphere_solver(double mu_r, params p) : mu_r_(mu_r), p_(p) {
    require(std::isfinite(mu_r) && mu_r > 0.0, "collinear_spheres.mu_r", mu_r, "must be positive and finite");
    require(p.tolerance > 0.0, "collinear_spheres.tolerance", p.tolerance, "must be positive");
    require(p.min_multipoles >= 1 && p.max_multipoles >= p.min_multipoles, "collinear_spheres.max_multipoles",
            p.max_multipoles, "must be at least min_multipoles >= 1");
  }
  explicit collinear_sphere_solver(double mu_r) : collinear_sphere_solver(mu_r, params{}) {}

  [[nodiscard]] double beta() const noexcept { return (mu_r_ - 1.0) / (mu_r_ + 2.0); }

  /// Converged solution for centres z (in units of a), automatic L.
  [[nodiscard]] collinear_result solve(const std::vector<double>& z) const {
    check(z);
    int L = p_.min_multipoles;
    collinear_result prev = solve_fixed(z, L);
    for (;;) {
      if (L >= p_.max_multipoles)
        throw solver_divergence("mrfluid: collinear_sphere_solver did not converge within max_multipoles", L,
                                prev.change);
      L = std::min(L + std::max(4, L / 2), p_.max_multipoles);
      collinear_result cur = solve_fixed(z, L);
      cur.change =
          std::max({change(cur.fz_par, prev.fz_par), change(cur.fz_perp, prev.fz_perp),
                    change(cur.fx, prev.fx), change(cur.m_par, prev.m_par), change(cur.m_perp, prev.m_perp)});
      if (cur.change < p_.tolerance) return cur;
      prev = std::move(cur);
    }
  }

  /// Solution with exactly L multipoles per sphere and order.
  [[nodiscard]] collinear_result solve_fixed(const std::vector<double>& z, int L) const {
    check(z);
    require(L >= 1, "collinear_spheres.multipoles", L, "must be at least 1");
    const std::size_t N = z.size();
    const double pi = std::numbers::pi, m0 = 4.0 * pi * beta();
    const order ax = solve_order(0, z, L), tr = solve_order(1, z, L);
    collinear_result r;
    r.multipoles = L;
    r.fz_par.assign(N, 0.0);
    r.fz_perp.assign(N, 0.0);
    r.fx.assign(N, 0.0);
    r.m_par.resize(N);
    r.m_perp.resize(N);
    for (std::size_t i = 0; i < N; ++i) {
      const auto base = static_cast<Eigen::Index>(i) * L;
      r.m_par[i] = 4.0 * pi * ax.A(base) / m0;
      r.m_perp[i] = 4.0 * pi * tr.A(base) / m0;
      for (int n = 1; n <= L; ++n) {
        const double nn = n;
        const double Aa = ax.A(base + n - 1), At = tr.A(base + n - 1);
        const double Ca = ax.C(static_cast<Eigen::Index>(i) * (L + 1) + n);  // C_(n+1)
        const double Ct = tr.C(static_cast<Eigen::Index>(i) * (L + 1) + n);
        r.fz_par[i] += -4.0 * pi * (nn + 1) * Aa * Ca;
        r.fz_perp[i] += -2.0 * pi * nn * (nn + 1) * (nn + 2) * At * Ct;
        r.fx[i] += -2.0 * pi * ((nn + 1) * (nn + 2) * Aa * Ct - nn * (nn + 1) * At * Ca);
      }
    }
    return r;
  }

 private:
  struct order {
    Eigen::VectorXd A;  ///< A_n^(i) at i L + n - 1
    Eigen::VectorXd C;  ///< C_k^(i) (other spheres only) at i (L + 1) + k - 1, k = 1..L+1
  };

  static double change(const std::vector<double>& a, const std::vector<double>& b) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      num = std::max(num, std::abs(a[i] - b[i]));
      den = std::max(den, std::abs(a[i]));
    }
    return den > 0 ? num / den : num;
  }

  void check(const std::vector<double>& z) const {
    require(z.size() >= 2, "collinear_spheres.count", z.size(), "must be at least 2");
    for (std::size_t i = 0; i < z.size(); ++i)
      for (std::size_t j = i + 1; j < z.size(); ++j)
        require(std::abs(z[i] - z[j]) - 2.0 >= p_.min_gap * (1 - 1e-12), "collinear_spheres.gap",
                std::abs(z[i] - z[j]) - 2.0, "must be at least min_gap = " + detail::to_text(p_.min_gap));
  }

  order solve_order(int m, const std::vector<double>& z, int L) const {
    const auto N = static_cast<Eigen::Index>(z.size());
    std::vector<long double> lf(static_cast<std::size_t>(2 * L + 3));
    lf[0] = 0;
    for (std::size_t i = 1; i < lf.size(); ++i) lf[i] = lf[i - 1] + std::log(static_cast<long double>(i));
    // G(i, j): (L + 1) x L translation block from sphere j's multipoles to sphere i's regular part
    const auto block = [&](Eigen::Index i, Eigen::Index j) {
      const double D = z[static_cast<std::size_t>(j)] - z[static_cast<std::size_t>(i)];
      const long double lr = -std::log(static_cast<long double>(std::abs(D)));
      Eigen::MatrixXd G(L + 1, L);
      for (int n = 1; n <= L; ++n)
        for (int k = 1; k <= L + 1; ++k) {
          const long double e = lf[static_cast<std::size_t>(n + k)] - lf[static_cast<std::size_t>(n - m)] -
                                lf[static_cast<std::size_t>(k + m)] +
                                static_cast<long double>(n + k + 1) * lr;
          const int parity = D > 0 ? n - m : k - m;
          G(k - 1, n - 1) = ((parity % 2) == 0 ? 1.0 : -1.0) * std::exp(static_cast<double>(e));
        }
      return G;
    };
    Eigen::VectorXd alpha(L);
    for (int n = 1; n <= L; ++n) alpha(n - 1) = n * (mu_r_ - 1.0) / (n * (mu_r_ + 1.0) + 1.0);
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(N * L, N * L);
    Eigen::MatrixXd Text = Eigen::MatrixXd::Zero(N * (L + 1), N * L);
    for (Eigen::Index i = 0; i < N; ++i)
      for (Eigen::Index j = 0; j < N; ++j) {
        if (i == j) continue;
        const Eigen::MatrixXd G = block(i, j);
        Text.block(i * (L + 1), j * L, L + 1, L) = G;
        S.block(i * L, j * L, L, L) += alpha.asDiagonal() * G.topRows(L);
      }
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N * L);
    for (Eigen::Index i = 0; i < N; ++i) rhs(i * L) = alpha(0);
    order o;
    o.A = S.partialPivLu().solve(rhs);
    o.C = Text * o.A;
    return o;
  }

  double mu_r_;
  params p_;
};

}  // namespace mrfluid
