// The exact magnetostatic solution for two identical, linearly magnetizable spheres in a uniform
// applied field (multipole re-expansion; Keaveny & Maxey, J. Comput. Phys. 227:9554, 2008,
// Sec. 3; Clercx & Bossis, Phys. Rev. E 48:2721, 1993). Usable on its own; the tabulated model
// (cutoff_tabulated.hpp) is built from it. Method, conventions and measured accuracy:
// docs/two_sphere.md.
//
// Geometry and units. Spheres of radius a, centres x_1, x_2, d = |x_2 - x_1|, e_r = (x_2 - x_1)/d
// (from 1 to 2), relative permeability mu_r = mu_p / mu_f, applied field H0 at angle theta to e_r.
// H = -grad(phi). By linearity H0 splits into its axial part H0 cos(theta) e_r (azimuthal order
// m = 0) and its transverse part (m = 1). Around each sphere the exterior potential is
//     phi = sum_n [ A_n (a/r)^(n+1) + C_n (r/a)^n ] P_n^m(cos t) cos(m p),
// where the C_n collect the applied field and the other sphere's multipoles re-expanded about
// this centre with the coaxial translation (singular -> regular) coefficients
//     r'^-(n+1) P_n^m(cos t') = (-1)^(n-m) sum_k (n+k)! / ((n-m)! (k+m)!) r^k / d^(n+k+1) P_k^m(cos t)
// (source a distance d along +e_r; unnormalized P_n^m, no Condon-Shortley phase). Continuity of
// phi and of mu dphi/dr on the surface gives A_n = -alpha_n C_n with
//     alpha_n = n (mu_r - 1) / (n (mu_r + 1) + 1),        alpha_1 = beta = (mu_r - 1)/(mu_r + 2).
// The mirror symmetry of the pair halves the unknowns (A_n^(2) = (-1)^(n+1) A_n^(1) for both
// orders), so each order is one dense L x L system, solved with Eigen's partial-pivot LU. All
// coefficients are dimensionless: the matrix entries are binomial * (a/d)^(n+k+1) <= 1.
//
// Output (force on sphere 2; sphere 1 gets the opposite force; no torque on either sphere):
//     F_r     = (3 mu_f m0^2 / (4 pi d^4)) (-2 f_par cos^2 theta + f_perp sin^2 theta)
//     F_theta = -(3 mu_f m0^2 / (4 pi d^4)) f_gamma sin(2 theta),    m0 = 4 pi beta a^3 H0,
// e_theta the polar unit vector (increasing theta: away from the field axis). Fixed point
// dipoles have f_par = f_perp = f_gamma = 1; all three tend to 1 as d -> infinity. The moments
// m_par, m_perp (per sphere, in units of m0) are the dipole coefficients 4 pi a^2 A_1.
//
// Forces are computed twice, independently:
//   direct: the force on sphere 2's multipoles in the field of sphere 1 (equivalent to the
//           Maxwell stress on a surface enclosing sphere 2), F_z = -mu_f Int q dphi_ext/dz with
//           the multipole moments of the equivalent magnetic charge q;
//   energy: F = -dW/dd, dF_theta = -(1/d) dW/dtheta with W = -(mu_f/2) H0 . (m_1 + m_2) (linear
//           media, fixed applied field); dA/dd from the differentiated linear system (exact).
// At convergence they agree to round-off; their difference is reported.
//
// Convergence: L grows (L <- L + max(4, L/2)) until f_par, f_perp, f_gamma and the moments change
// by less than params.tolerance (relative) between two successive L; the larger L is used and
// reported. Near contact at large mu_r the series converges slowly (the attraction at contact
// grows without bound as mu_r -> infinity); gaps below params.min_gap are refused
// (invalid_parameter) and a series that has not converged by params.max_multipoles throws
// solver_divergence.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// Dimensionless two-sphere solution at one separation (see the header comment).
struct two_sphere_result {
  double d_over_a = 0;        ///< centre distance / radius
  double f_par = 1;           ///< axial force factor (direct multipole force)
  double f_perp = 1;          ///< transverse force factor (direct)
  double f_gamma = 1;         ///< tangential force factor (direct)
  double f_par_energy = 1;    ///< f_par from -dW/dd
  double f_perp_energy = 1;   ///< f_perp from -dW/dd
  double f_gamma_energy = 1;  ///< f_gamma from -(1/d) dW/dtheta = (m_par - m_perp) / (3 x)
  double m_par = 1;           ///< axial moment of each sphere / m0
  double m_perp = 1;          ///< transverse moment of each sphere / m0
  int multipoles = 0;         ///< L used (per sphere and per azimuthal order)
  double change = 0;          ///< largest relative change between the last two L (0 for a fixed L)
};

/// Convergence and range settings of two_sphere_solver.
struct two_sphere_params {
  double tolerance = 1e-10;   ///< relative change of the results between successive L
  int min_multipoles = 4;     ///< first L tried
  int max_multipoles = 1200;  ///< beyond this: solver_divergence
  double min_gap = 1e-3;      ///< smallest gap (d - 2a)/a accepted
};

/// Exact solver for two identical linearly magnetizable spheres (multipole re-expansion).
class two_sphere_solver {
 public:
  using params = two_sphere_params;

  explicit two_sphere_solver(double mu_r, params p = {}) : mu_r_(mu_r), p_(p) {
    require(std::isfinite(mu_r) && mu_r > 0.0, "two_sphere.mu_r", mu_r, "must be positive and finite");
    require(p.tolerance > 0.0, "two_sphere.tolerance", p.tolerance, "must be positive");
    require(p.min_multipoles >= 1, "two_sphere.min_multipoles", p.min_multipoles, "must be at least 1");
    require(p.max_multipoles >= p.min_multipoles, "two_sphere.max_multipoles", p.max_multipoles,
            "must be at least min_multipoles");
    require(p.min_gap > 0.0, "two_sphere.min_gap", p.min_gap,
            "must be positive (touching spheres are refused)");
  }

  [[nodiscard]] double mu_r() const noexcept { return mu_r_; }
  [[nodiscard]] double beta() const noexcept { return (mu_r_ - 1.0) / (mu_r_ + 2.0); }
  [[nodiscard]] const params& parameters() const noexcept { return p_; }

  /// Converged solution at centre distance d/a (automatic L).
  [[nodiscard]] two_sphere_result solve(double d_over_a) const {
    check_distance(d_over_a);
    int L = p_.min_multipoles;
    two_sphere_result prev = solve_fixed(d_over_a, L);
    for (;;) {
      const int next = L + std::max(4, L / 2);
      if (L >= p_.max_multipoles)
        throw solver_divergence(
            "mrfluid: two_sphere_solver did not converge at d/a = " + detail::to_text(d_over_a) +
                ", mu_r = " + detail::to_text(mu_r_) + " within max_multipoles",
            L, prev.change);
      L = std::min(next, p_.max_multipoles);
      two_sphere_result cur = solve_fixed(d_over_a, L);
      const double change =
          std::max({rel(cur.f_par, prev.f_par), rel(cur.f_perp, prev.f_perp), rel(cur.f_gamma, prev.f_gamma),
                    rel(cur.m_par, prev.m_par), rel(cur.m_perp, prev.m_perp)});
      cur.change = change;
      if (change < p_.tolerance) return cur;
      prev = cur;
    }
  }

  /// Solution with exactly L multipoles per sphere and order (L = 1: the mutual point dipoles).
  [[nodiscard]] two_sphere_result solve_fixed(double d_over_a, int L) const {
    require(std::isfinite(d_over_a) && d_over_a > 2.0, "two_sphere.d_over_a", d_over_a,
            "must exceed 2 (spheres must not touch or overlap)");
    require(L >= 1, "two_sphere.multipoles", L, "must be at least 1");
    const double rho = 1.0 / d_over_a;
    const double d = d_over_a;  // lengths in units of a, H0 = 1, mu_f = 1
    const double b = beta();
    const double pi = std::numbers::pi;
    const double m0 = 4.0 * pi * b;
    const double pref = 3.0 * m0 * m0 / (4.0 * pi * d * d * d * d);
    const double x = b * rho * rho * rho;

    const order_solution ax = solve_order(0, rho, L);
    const order_solution tr = solve_order(1, rho, L);

    two_sphere_result r;
    r.d_over_a = d_over_a;
    r.multipoles = L;
    r.m_par = 4.0 * pi * ax.A(0) / m0;
    r.m_perp = 4.0 * pi * tr.A(0) / m0;
    // direct forces on sphere 2 (see docs/two_sphere.md for the derivation)
    double fz_ax = 0, fz_tr = 0, fx = 0;
    for (int n = 1; n <= L; ++n) {
      const double nn = n;
      fz_ax += (nn + 1) * ax.A(n - 1) * ax.ext(n - 1);
      fz_tr += nn * (nn + 1) * (nn + 2) * tr.A(n - 1) * tr.ext(n - 1);
      fx += (nn + 1) * (nn + 2) * ax.A(n - 1) * tr.ext(n - 1) + nn * (nn + 1) * tr.A(n - 1) * ax.ext(n - 1);
    }
    fz_ax *= -4.0 * pi;
    fz_tr *= 2.0 * pi;
    fx *= 2.0 * pi;
    r.f_par = -fz_ax / (2.0 * pref);
    r.f_perp = fz_tr / pref;
    r.f_gamma = fx / (2.0 * pref);
    // energy derivative: W = -mu_f H0 m (m per sphere), F = -dW/dd = 4 pi dA_1/dd
    r.f_par_energy = -(4.0 * pi * ax.dA1) / (2.0 * pref);
    r.f_perp_energy = (4.0 * pi * tr.dA1) / pref;
    r.f_gamma_energy = (r.m_par - r.m_perp) / (3.0 * x);
    return r;
  }

 private:
  struct order_solution {
    Eigen::VectorXd A;  ///< A_1..A_L of sphere 1 (unit H0, unit a)
    Eigen::VectorXd
        ext;         ///< ext(n) = (T A)_(n+1), n = 1..L: sphere 2's external-field coefficient, sign-reduced
    double dA1 = 0;  ///< dA_1/dd (d in units of a)
  };

  static double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), 1e-300); }

  void check_distance(double d_over_a) const {
    require(std::isfinite(d_over_a) && d_over_a - 2.0 >= p_.min_gap * (1.0 - 1e-12), "two_sphere.d_over_a",
            d_over_a, "must be at least 2 + min_gap (" + detail::to_text(p_.min_gap) + ")");
  }

  // Reduced translation matrix entries for order m, row k, column n (1-based):
  //   m = 0: (n+k)!/(n! k!) rho^(n+k+1)        m = 1: (n+k)!/((n-1)! (k+1)!) rho^(n+k+1)
  // from a table of ln(i!) in long double (the exponent is summed in long double, then one exp).
  static Eigen::MatrixXd translation(int m, int L, double rho) {
    std::vector<long double> lf(static_cast<std::size_t>(2 * L + 3));
    lf[0] = 0;
    for (std::size_t i = 1; i < lf.size(); ++i) lf[i] = lf[i - 1] + std::log(static_cast<long double>(i));
    const long double log_rho = std::log(static_cast<long double>(rho));
    Eigen::MatrixXd T(L + 1, L);
    for (int n = 1; n <= L; ++n)
      for (int k = 1; k <= L + 1; ++k) {
        const long double e = lf[static_cast<std::size_t>(n + k)] - lf[static_cast<std::size_t>(n - m)] -
                              lf[static_cast<std::size_t>(k + m)] +
                              static_cast<long double>(n + k + 1) * log_rho;
        T(k - 1, n - 1) = std::exp(static_cast<double>(e));
      }
    return T;
  }

  // Solves (I - s D_alpha T) A = alpha_1 e_1 with s = +1 (m = 0) or -1 (m = 1), T the reduced
  // translation matrix: the mirror-reduced boundary conditions of the pair.
  order_solution solve_order(int m, double rho, int L) const {
    const double s = (m == 0) ? 1.0 : -1.0;
    const Eigen::MatrixXd T = translation(m, L, rho);
    Eigen::VectorXd alpha(L);
    for (int n = 1; n <= L; ++n) alpha(n - 1) = n * (mu_r_ - 1.0) / (n * (mu_r_ + 1.0) + 1.0);
    Eigen::MatrixXd S = Eigen::MatrixXd::Identity(L, L) - s * alpha.asDiagonal() * T.topRows(L);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(L);
    rhs(0) = alpha(0);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(S);
    order_solution out;
    out.A = lu.solve(rhs);
    out.ext = (T * out.A).tail(L);
    // d/dd of rho^(n+k+1) = -(n+k+1)/d rho^(n+k+1), d = 1/rho
    Eigen::MatrixXd dT(L, L);
    for (int k = 1; k <= L; ++k)
      for (int n = 1; n <= L; ++n) dT(k - 1, n - 1) = -(n + k + 1) * rho * T(k - 1, n - 1);
    const Eigen::VectorXd dA = lu.solve(s * (alpha.asDiagonal() * (dT * out.A)).eval());
    out.dA1 = dA(0);
    return out;
  }

  double mu_r_;
  params p_;
};

/// The force on sphere 2 [N] of a pair with force factors (f_par, f_perp, f_gamma), in vector form:
/// r = x_2 - x_1, k = 4 pi beta a^3 (so m0 = k |H0|), h = H0, e = r / |r|, c = h . e,
///   F = (3 mu_f k^2 / (4 pi d^4)) [ (-2 f_par c^2 + f_perp (|h|^2 - c^2)) e + 2 f_gamma c (h - c e) ],
/// which is F_r e_r + F_theta e_theta of the header comment (e_theta = (cos(theta) e - h^) / sin(theta)).
/// f = 1 gives the fixed point-dipole force dipole::force(mu_f, m0, m0, r). Sphere 1 gets -F.
template <class Vec>
[[nodiscard]] inline Vec two_sphere_force(typename Vec::Scalar f_par, typename Vec::Scalar f_perp,
                                          typename Vec::Scalar f_gamma, typename Vec::Scalar k,
                                          typename Vec::Scalar mu_f, const Vec& h, const Vec& r,
                                          typename Vec::Scalar inv_d) {
  using Real = typename Vec::Scalar;
  const Vec e = r * inv_d;
  const Real c = h.dot(e);
  const Real inv_d2 = inv_d * inv_d;
  const Real pref = Real(3) * mu_f * k * k / (Real(4) * std::numbers::pi_v<Real>)*inv_d2 * inv_d2;
  return pref * ((-Real(2) * f_par * c * c + f_perp * (h.squaredNorm() - c * c)) * e +
                 Real(2) * f_gamma * c * (h - c * e));
}

/// The same, computing 1/|r|.
template <class Vec>
[[nodiscard]] inline Vec two_sphere_force(typename Vec::Scalar f_par, typename Vec::Scalar f_perp,
                                          typename Vec::Scalar f_gamma, typename Vec::Scalar k,
                                          typename Vec::Scalar mu_f, const Vec& h, const Vec& r) {
  return two_sphere_force(f_par, f_perp, f_gamma, k, mu_f, h, r, typename Vec::Scalar(1) / r.norm());
}

/// The moment [A m^2] of either sphere of the pair: k (m_par (h.e) e + m_perp (h - (h.e) e)),
/// k = 4 pi beta a^3, with the moment factors of two_sphere_result.
template <class Vec>
[[nodiscard]] inline Vec two_sphere_moment(typename Vec::Scalar m_par, typename Vec::Scalar m_perp,
                                           typename Vec::Scalar k, const Vec& h, const Vec& r) {
  const Vec e = r.normalized();
  const Vec h_par = h.dot(e) * e;
  return k * (m_par * h_par + m_perp * (h - h_par));
}

}  // namespace mrfluid
