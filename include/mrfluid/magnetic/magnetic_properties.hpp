// Magnetic properties of a suspension of linearly magnetizable spheres (seed Sec. 2.5, Eq. 2.15).
//
// Unit convention (SI throughout, "H convention"): H in A/m, B = mu H in T, permeabilities in
// H/m = N/A^2, dipole moments m in A m^2 with m = C_p H, so C_p is a volume [m^3]. The dipole
// field H(m, r) = (3 (m.r^) r^ - m) / (4 pi r^3) is in A/m, the flux density B = mu_f H, and
// the force F = grad(m_2 . B_1) = mu_f grad(m_2 . H_1) is in newtons (N/A^2 * A m^2 * A/m / m).
//
//   mu_r  = mu_p / mu_f                       permeability ratio (relative permeability of the
//                                             particles in the fluid; not a susceptibility)
//   chi_e = 3 (mu_r - 1) / (mu_r + 2)         effective susceptibility (= 3 beta, Clausius-Mossotti)
//   C_p   = V_p chi_e = 4 pi R^3 beta         V_p = 4 pi R^3 / 3                          (Eq. 2.15)
//
// The applied field H0 is a Dim-vector of any direction. In a 2D (monolayer) scene the particles
// are spheres whose moments lie in the plane: the 3D dipole field is evaluated in the plane,
// which is what the seed does (Sec. 6) and what particle_set assumes (spheres in 2D).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
struct magnetic_properties {
  static_assert(Dim == 2 || Dim == 3, "magnetic_properties: dimension must be 2 or 3");
  using vector = Eigen::Matrix<Real, Dim, 1>;

  Real mu_f = Real(4e-7) * std::numbers::pi_v<Real>;  ///< fluid permeability [N/A^2] (default: mu_0)
  Real mu_p = Real(2000) * Real(4e-7) * std::numbers::pi_v<Real>;  ///< particle permeability [N/A^2]
  vector H0 = vector::Zero();                                      ///< applied field [A/m], any direction

  /// The seed's magnetics (Han et al. 2010, Sec. 6): the default permeabilities (mu_0 and
  /// 2000 mu_0) and H0 = 1.33e4 A/m along the last axis (upwards in a 2D scene).
  [[nodiscard]] static magnetic_properties seed() {
    magnetic_properties p;
    p.H0[Dim - 1] = Real(1.33e4);
    return p;
  }

  /// The permeability ratio mu_r = mu_p / mu_f (the particles' permeability relative to the
  /// fluid's; the two_sphere solver's mu_r).
  [[nodiscard]] Real permeability_ratio() const noexcept { return mu_p / mu_f; }
  /// Deprecated name of permeability_ratio(): it is not a susceptibility.
  [[nodiscard, deprecated("use permeability_ratio(): mu_p / mu_f is not a susceptibility")]] Real chi()
      const noexcept {
    return permeability_ratio();
  }
  /// Effective susceptibility chi_e = 3 (mu_r - 1) / (mu_r + 2) (in (-3/2, 3)).
  [[nodiscard]] Real chi_e() const noexcept {
    return Real(3) * (permeability_ratio() - Real(1)) / (permeability_ratio() + Real(2));
  }
  /// Clausius-Mossotti factor beta = (mu_r - 1) / (mu_r + 2) = chi_e / 3.
  [[nodiscard]] Real beta() const noexcept {
    return (permeability_ratio() - Real(1)) / (permeability_ratio() + Real(2));
  }
  /// C_p = V_p chi_e [m^3] of a sphere of radius R (Eq. 2.15).
  [[nodiscard]] Real C_p(Real R) const noexcept {
    return Real(4) / Real(3) * std::numbers::pi_v<Real> * R * R * R * chi_e();
  }
  /// The isolated (primary) moment C_p H0 [A m^2] of a sphere of radius R.
  [[nodiscard]] vector primary_moment(Real R) const { return C_p(R) * H0; }

  /// Throws invalid_parameter naming the first bad value.
  void validate() const {
    require(std::isfinite(mu_f) && mu_f > Real(0), "magnetic.mu_f", mu_f, "must be positive and finite");
    require(std::isfinite(mu_p) && mu_p > Real(0), "magnetic.mu_p", mu_p, "must be positive and finite");
    require(H0.allFinite(), "magnetic.H0", H0.norm(), "must be finite");
  }
};

}  // namespace mrfluid
