// The dimensionless groups of an MR-fluid scene and the closed forms the scene planner is built on
// (docs/planning.md states each definition with its constant factors; the literature differs).
//
//   magnetic stress   sigma_m = mu_f beta^2 H0^2                                  [Pa]
//   magnetic time     t_m = eta / sigma_m                                         [s]
//   Mason number      Mn = eta gamma_dot / (2 mu_f beta^2 H0^2) = gamma_dot t_m / 2
//   Reynolds number   Re = rho U L / eta        (particle: L = R; channel: L = W, U = v0)
//   lattice Mach      Ma = U / c_s,  c_s = h / (sqrt(3) dt)
//   response time     t_p = m / (6 pi eta R) = 2 rho_p R^2 / (9 eta)  (a sphere, Stokes drag)
//   Stokes number     St = t_p / t_ref,  t_ref = t_m, or min(t_m, 1/gamma_dot) under shear
//
// beta = (mu_r - 1)/(mu_r + 2) is the Clausius-Mossotti factor, mu_f the carrier's absolute
// permeability, eta its dynamic viscosity. With these, a sphere of radius R has the point-dipole
// moment m0 = 4 pi beta R^3 H0 (seed Eq. 2.15) and two touching spheres along the field attract
// with F = 6 mu_f m0^2 / (4 pi (2R)^4) (fixed moments); mutual moments of the pair are
// m0 / (1 - 2 beta (R/r)^3).
//
// Free-draining approach of two spheres along the field (Stokes drag 6 pi eta R on each, no
// hydrodynamic interaction): with u = r/R, dr/dt = -2 F(r) / (6 pi eta R) integrates to
//   fixed moments:  t(u0 -> u1) = (t_m / 40) (u0^5 - u1^5)
//   mutual moments: t(u0 -> u1) = (t_m / 8) [ (u0^5 - u1^5)/5 - 2 beta (u0^2 - u1^2)
//                                            + 4 beta^2 (1/u1 - 1/u0) ]
// (docs/planning.md derives both).
#pragma once

#include <cmath>
#include <numbers>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// beta = (mu_r - 1)/(mu_r + 2) of the permeability ratio mu_r = mu_p / mu_f.
[[nodiscard]] inline double clausius_mossotti(double permeability_ratio) {
  require(std::isfinite(permeability_ratio) && permeability_ratio > 0.0, "permeability_ratio",
          permeability_ratio, "must be positive and finite");
  return (permeability_ratio - 1.0) / (permeability_ratio + 2.0);
}

/// sigma_m = mu_f beta^2 H0^2 [Pa], the stress scale of the magnetic interaction.
[[nodiscard]] inline double magnetic_stress(double mu_f, double beta, double H0) noexcept {
  return mu_f * beta * beta * H0 * H0;
}

/// t_m = eta / (mu_f beta^2 H0^2) [s], the time a magnetic stress takes to move a viscous fluid.
[[nodiscard]] inline double magnetic_time(double eta, double mu_f, double beta, double H0) {
  const double s = magnetic_stress(mu_f, beta, H0);
  require(s > 0.0, "magnetic_stress", s, "must be positive (a field and magnetizable particles)");
  return eta / s;
}

/// Mn = eta gamma_dot / (2 mu_f beta^2 H0^2): viscous against magnetic stress.
[[nodiscard]] inline double mason_number(double eta, double shear_rate, double mu_f, double beta, double H0) {
  return 0.5 * shear_rate * magnetic_time(eta, mu_f, beta, H0);
}

/// Re = rho U L / eta.
[[nodiscard]] inline double reynolds_number(double rho, double speed, double length, double eta) noexcept {
  return rho * std::abs(speed) * length / eta;
}

/// Ma = U / c_s with the lattice speed of sound c_s = h / (sqrt(3) dt).
[[nodiscard]] inline double lattice_mach_number(double speed, double h, double dt) noexcept {
  return std::abs(speed) * dt * std::sqrt(3.0) / h;
}

/// t_p = m / (6 pi eta R) = 2 rho_p R^2 / (9 eta) [s] of a sphere.
[[nodiscard]] inline double particle_response_time(double rho_p, double R, double eta) noexcept {
  return 2.0 * rho_p * R * R / (9.0 * eta);
}

/// m0 = 4 pi beta R^3 H0 [A m^2], the point-dipole moment of an isolated sphere (seed Eq. 2.15).
[[nodiscard]] inline double isolated_moment(double R, double beta, double H0) noexcept {
  return 4.0 * std::numbers::pi * beta * R * R * R * H0;
}

/// The attraction of two touching spheres along the field with fixed point moments,
/// 6 mu_f m0^2 / (4 pi (2R)^4) [N].
[[nodiscard]] inline double touching_force_fixed(double mu_f, double R, double beta, double H0) noexcept {
  const double m0 = isolated_moment(R, beta, H0);
  return 6.0 * mu_f * m0 * m0 / (4.0 * std::numbers::pi * std::pow(2.0 * R, 4));
}

/// F_mutual / F_fixed of a pair along the field at centre distance u = r/R: 1/(1 - 2 beta/u^3)^2.
[[nodiscard]] inline double mutual_pair_factor(double beta, double u) noexcept {
  const double s = 1.0 - 2.0 * beta / (u * u * u);
  return 1.0 / (s * s);
}

/// Free-draining approach time of two fixed dipoles from u0 = r0/R to u1 = r1/R (header comment).
[[nodiscard]] inline double pair_approach_time_fixed(double t_m, double u0, double u1) noexcept {
  return t_m / 40.0 * (std::pow(u0, 5) - std::pow(u1, 5));
}

/// Free-draining approach time of two mutual dipoles from u0 to u1 (header comment).
[[nodiscard]] inline double pair_approach_time_mutual(double t_m, double beta, double u0,
                                                      double u1) noexcept {
  return t_m / 8.0 *
         ((std::pow(u0, 5) - std::pow(u1, 5)) / 5.0 - 2.0 * beta * (u0 * u0 - u1 * u1) +
          4.0 * beta * beta * (1.0 / u1 - 1.0 / u0));
}

}  // namespace mrfluid
