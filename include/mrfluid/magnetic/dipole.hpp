// Point-dipole field, force, torque and energy of one pair: tiny inlinable evaluators that the
// pair loops of fixed_dipole and mutual_dipole (and the solvers) call (HOOMD EvaluatorPairDipole
// style). SI units, H convention (see magnetic_properties.hpp). Valid for any two moment
// vectors, in 3D and in the plane (2D: spheres with in-plane moments, 3D field in the plane).
//
// With r = x_2 - x_1 (from the source dipole 1 to the target 2), r^ = r / r:
//   H_1(r)   = (3 (m_1.r^) r^ - m_1) / (4 pi r^3)                                      (Eq. 2.16)
//   U_12     = -mu m_2 . H_1(r) = -mu / (4 pi r^3) [3 (m_1.r^)(m_2.r^) - m_1.m_2]       (energy)
//   F_2      = grad_r (m_2 . B_1) = -grad_r U_12                                          (Eq. 2.18)
//            = 3 mu / (4 pi r^4) [ (m_1.r^) m_2 + (m_2.r^) m_1 + (m_1.m_2) r^ - 5 (m_1.r^)(m_2.r^) r^ ]
//   T_2      = m_2 x B_1(r) = mu m_2 x H_1(r)                                            (torque on 2)
//   F_1      = -F_2 exactly (the expression is odd in r and symmetric in m_1, m_2).
//
// For equal parallel moments m along a unit vector z, theta = angle(z, r^), e_theta the polar
// unit vector, F_2 = 3 mu m^2 / (4 pi r^4) [(1 - 3 cos^2 theta) e_r - sin(2 theta) e_theta], i.e.
//   F_n = -(3 mu / 4 pi) m^2 / r^4 (3 cos^2 theta - 1)   (> 0 repulsion, < 0 attraction; Eq. 2.19)
//   F_tau = -(3 mu / 4 pi) m^2 / r^4 sin(2 theta)        (along e_theta; Eq. 2.20)
// F_n changes sign at theta_c = arccos(1/sqrt 3) = 54.7356 deg (the seed prints 54.47 deg).
// When both moments are collinear with r^ or both perpendicular to it (and parallel to each
// other), H_1 at 2 is parallel to m_2 and the torque vanishes; the force is then purely radial.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "mrfluid/config.hpp"

namespace mrfluid::dipole {

template <class Real>
inline constexpr Real inv_four_pi = Real(1) / (Real(4) * std::numbers::pi_v<Real>);

/// The field H [A/m] at displacement r (from the dipole) of a dipole m [A m^2] (Eq. 2.16).
template <class Vec>
MRFLUID_ALWAYS_INLINE Vec field(const Vec& m, const Vec& r) {
  using Real = typename Vec::Scalar;
  const Real r2 = r.squaredNorm();
  const Real inv_r2 = Real(1) / r2;
  const Real inv_r3 = inv_r2 / std::sqrt(r2);
  return (inv_four_pi<Real> * inv_r3) * (Real(3) * m.dot(r) * inv_r2 * r - m);
}

/// The force of Eq. 2.18 from its prefactor pref = 3 mu / (4 pi r^4) and the unit vector e from
/// dipole 1 to dipole 2: pref [(m1.e) m2 + (m2.e) m1 + (m1.m2 - 5 (m1.e)(m2.e)) e], the force on 2.
/// The one place the formula is written: force() below and mutual_dipole's pass over the pair
/// geometry of its moment solve (which has pref from 1 / (4 pi r^3)) call it.
template <class Vec>
MRFLUID_ALWAYS_INLINE Vec force_from_unit(typename Vec::Scalar pref, const Vec& m1, const Vec& m2,
                                          const Vec& e) {
  using Real = typename Vec::Scalar;
  const Real a = m1.dot(e), b = m2.dot(e);
  return pref * (a * m2 + b * m1 + (m1.dot(m2) - Real(5) * a * b) * e);
}

/// The force [N] on dipole m2 at x2 exerted by dipole m1 at x1, r = x2 - x1, in a medium of
/// permeability mu (Eq. 2.18 in vector form).
template <class Vec>
MRFLUID_ALWAYS_INLINE Vec force(typename Vec::Scalar mu, const Vec& m1, const Vec& m2, const Vec& r) {
  using Real = typename Vec::Scalar;
  const Real r2 = r.squaredNorm();
  const Real inv_r = Real(1) / std::sqrt(r2);
  const Vec e = r * inv_r;
  const Real inv_r4 = inv_r * inv_r * inv_r * inv_r;
  return force_from_unit(Real(3) * mu * inv_four_pi<Real> * inv_r4, m1, m2, e);
}

/// The same force with the distance |r| already known (the pair loops have it).
template <class Vec>
MRFLUID_ALWAYS_INLINE Vec force(typename Vec::Scalar mu, const Vec& m1, const Vec& m2, const Vec& r,
                                typename Vec::Scalar r_norm) {
  using Real = typename Vec::Scalar;
  const Real inv_r = Real(1) / r_norm;
  const Vec e = r * inv_r;
  const Real inv_r2 = inv_r * inv_r;
  return force_from_unit(Real(3) * mu * inv_four_pi<Real> * inv_r2 * inv_r2, m1, m2, e);
}

/// The interaction energy [J] U = -mu m2 . H_1(r) of two dipoles, r = x2 - x1.
template <class Vec>
MRFLUID_ALWAYS_INLINE typename Vec::Scalar energy(typename Vec::Scalar mu, const Vec& m1, const Vec& m2,
                                                  const Vec& r) {
  return -mu * m2.dot(field(m1, r));
}

/// The torque [N m] m2 x mu H_1(r) on dipole m2 (3D vectors; in 2D use torque_z).
template <class Real>
MRFLUID_ALWAYS_INLINE Eigen::Matrix<Real, 3, 1> torque(Real mu, const Eigen::Matrix<Real, 3, 1>& m1,
                                                       const Eigen::Matrix<Real, 3, 1>& m2,
                                                       const Eigen::Matrix<Real, 3, 1>& r) {
  return mu * m2.cross(field(m1, r));
}

/// The z-torque [N m] on an in-plane dipole m2 (2D scenes).
template <class Real>
MRFLUID_ALWAYS_INLINE Real torque_z(Real mu, const Eigen::Matrix<Real, 2, 1>& m1,
                                    const Eigen::Matrix<Real, 2, 1>& m2, const Eigen::Matrix<Real, 2, 1>& r) {
  const Eigen::Matrix<Real, 2, 1> h = field(m1, r);
  return mu * (m2[0] * h[1] - m2[1] * h[0]);
}

/// The pair evaluator of the force loops, in the pair_loop convention: d = x_j - x_i, returns the
/// force on i exerted by j. Stateless apart from the permeability and the moments it reads.
template <int Dim, class Real>
struct pair_evaluator {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  Real mu;
  const vector* moment;
  MRFLUID_ALWAYS_INLINE vector operator()(std::uint32_t i, std::uint32_t j, const vector& d, Real r) const {
    // force on j from i is force(mu, m_i, m_j, d); on i it is the opposite.
    return -force(mu, moment[i], moment[j], d, r);
  }
};

/// A smooth switch S(r) that takes a pair interaction from full strength at r_s to zero at the
/// cutoff r_c: S = 1 for r <= r_s, S = 1 - t^2 (3 - 2 t) with t = (r - r_s) / (r_c - r_s) between,
/// so S and S' are continuous (S' = 0 at both ends). The switched pair energy is S U, and its force
/// at fixed moments S F - S' U e (e from 1 to 2): the gradient of the switched energy, so a
/// switched, undamped system conserves its energy where a sharp cutoff jumps. r_s = r_c: no switch.
/// value() and slope() hold for any r < r_c (t is clamped at 0: exactly 1 and 0 inside r_s), so the
/// pair loops need no branch.
template <class Real>
struct smooth_switch {
  Real r_s, inv_width;  // r_c = r_s + 1 / inv_width
  smooth_switch(Real start, Real cutoff) noexcept : r_s(start), inv_width(Real(1) / (cutoff - start)) {}
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real t(Real r) const noexcept {
    return std::max(Real(0), (r - r_s) * inv_width);
  }
  /// S(r), r < r_c.
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real value(Real r) const noexcept {
    const Real x = t(r);
    return Real(1) - x * x * (Real(3) - Real(2) * x);
  }
  /// dS/dr, r < r_c.
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real slope(Real r) const noexcept {
    const Real x = t(r);
    return Real(-6) * x * (Real(1) - x) * inv_width;
  }
};

/// The switched force on dipole m2 from m1 (r = x2 - x1, |r| = r_norm < r_c): S F - S' U e, with
/// F exactly force()'s (inside r_s: S = 1, S' = 0, the sharp force's value).
template <class Vec>
MRFLUID_ALWAYS_INLINE Vec switched_force(typename Vec::Scalar mu, const Vec& m1, const Vec& m2, const Vec& r,
                                         typename Vec::Scalar r_norm,
                                         const smooth_switch<typename Vec::Scalar>& sw) {
  using Real = typename Vec::Scalar;
  const Real inv_r = Real(1) / r_norm;
  const Vec e = r * inv_r;
  const Real inv_r2 = inv_r * inv_r;
  const Vec f = force_from_unit(Real(3) * mu * inv_four_pi<Real> * inv_r2 * inv_r2, m1, m2, e);
  // U = -mu / (4 pi r^3) [3 (m1.e)(m2.e) - m1.m2] from the same unit vector
  const Real u = -mu * inv_four_pi<Real> * inv_r2 * inv_r * (Real(3) * m1.dot(e) * m2.dot(e) - m1.dot(m2));
  return sw.value(r_norm) * f - (sw.slope(r_norm) * u) * e;
}

/// The switched pair energy S U [J] (r = x2 - x1, |r| < r_c).
template <class Vec>
MRFLUID_ALWAYS_INLINE typename Vec::Scalar switched_energy(typename Vec::Scalar mu, const Vec& m1,
                                                           const Vec& m2, const Vec& r,
                                                           const smooth_switch<typename Vec::Scalar>& sw) {
  return sw.value(r.norm()) * energy(mu, m1, m2, r);
}

/// pair_evaluator with the smooth switch.
template <int Dim, class Real>
struct switched_pair_evaluator {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  Real mu;
  const vector* moment;
  smooth_switch<Real> sw;
  MRFLUID_ALWAYS_INLINE vector operator()(std::uint32_t i, std::uint32_t j, const vector& d, Real r) const {
    return -switched_force(mu, moment[i], moment[j], d, r, sw);
  }
};

}  // namespace mrfluid::dipole
