// One conversion object between the fluid (lattice units) and the particles (seed Eq. 4.2, and
// the quasi-3D factor 2R of Eq. 3.13), built on core/units.hpp's unit_converter.
//
// The lattice units are h (length), dt (time) and the fluid density rho (so mass rho h^3). With
// u = h u_bar, t = dt t_bar, the particle equation (seed Eq. 2.1) M u'' + C_d u' = F becomes,
// after division by the force unit rho h^4 / dt^2 = rho c^2 h^2 (c = h/dt),
//
//   M_bar u_bar'' + C_bar u_bar' = F_bar,
//   M_bar = M / (rho h^3),  C_bar = C_d dt / (rho h^3),  F_bar = F / (rho c^2 h^2),
//   u_bar' = u' / c,  u_bar'' = u'' dt / c,
//
// and the rotational equation I w' + C_r w = T likewise with I_bar = I / (rho h^5),
// w_bar = w dt, C_r_bar = C_r dt / (rho h^5), T_bar = T / (rho c^2 h^3). The seed's printed Eq. 4.2
// is garbled (its scales are not mutually consistent: M/h^3 is a density, F_m/c^2 a mass per
// length); docs/coupling.md writes the derivation out.
//
// Quasi-3D (2D lattice, seed Eq. 3.13): the populations are per unit depth, so the hydrodynamic
// force summed over a 2D lattice is a force per unit depth F' [rho h^3/dt^2]. The seed turns it
// into a force on the sphere by the factor 2R (the sphere's depth): F = 2R F'. In lattice units
// F_bar = (2R/h) F'_bar, the same for the torque. This is a modelling convention (a cylinder of
// length 2R stands in for the sphere), not an identity; it is what the seed uses.
#pragma once

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/units.hpp"

namespace mrfluid {

template <int Dim>
class coupling_units {
 public:
  static_assert(Dim == 2 || Dim == 3, "coupling_units: dimension must be 2 or 3");
  static constexpr int dimension = Dim;

  explicit coupling_units(const unit_converter& fluid) : u_(fluid) {}

  [[nodiscard]] const unit_converter& fluid() const noexcept { return u_; }

  // ---- hydrodynamic force and torque from the lattice ------------------------------------------
  /// The lattice force on a particle of radius r_lattice (lattice units) from the PSM sum: in 2D
  /// the sum is per unit depth and is multiplied by 2 r_lattice (seed Eq. 3.13); in 3D unchanged.
  [[nodiscard]] double hydrodynamic_force_to_particle(double lattice_sum, double r_lattice) const {
    if constexpr (Dim == 2) {
      require(r_lattice > 0.0, "radius (lattice units)", r_lattice, "must be positive");
      return 2.0 * r_lattice * lattice_sum;
    } else {
      return lattice_sum;
    }
  }
  /// The same factor for the torque (2D: torque per unit depth times 2R).
  [[nodiscard]] double hydrodynamic_torque_to_particle(double lattice_sum, double r_lattice) const {
    return hydrodynamic_force_to_particle(lattice_sum, r_lattice);
  }
  /// The PSM force sum [lattice units] on a particle of physical radius r [m], in newtons.
  [[nodiscard]] double hydrodynamic_force_to_physical(double lattice_sum, double radius_m) const {
    return u_.force_to_physical(hydrodynamic_force_to_particle(lattice_sum, u_.length_to_lattice(radius_m)));
  }
  /// The PSM torque sum [lattice units] on a particle of physical radius r [m], in N m.
  [[nodiscard]] double hydrodynamic_torque_to_physical(double lattice_sum, double radius_m) const {
    return u_.torque_to_physical(
        hydrodynamic_torque_to_particle(lattice_sum, u_.length_to_lattice(radius_m)));
  }

  // ---- the particle equation in lattice units (Eq. 4.2, derived) -------------------------------
  /// M_bar = M / (rho h^3)
  [[nodiscard]] double mass_to_lattice(double kg) const noexcept { return u_.mass_to_lattice(kg); }
  [[nodiscard]] double mass_to_physical(double m) const noexcept { return u_.mass_to_physical(m); }
  /// I_bar = I / (rho h^5)
  [[nodiscard]] double inertia_to_lattice(double kg_m2) const noexcept {
    const double h = u_.lattice_spacing();
    return u_.mass_to_lattice(kg_m2) / (h * h);
  }
  [[nodiscard]] double inertia_to_physical(double i) const noexcept {
    const double h = u_.lattice_spacing();
    return u_.mass_to_physical(i) * h * h;
  }
  /// C_bar = C_d dt / (rho h^3) (translational damping coefficient [kg/s])
  [[nodiscard]] double damping_to_lattice(double kg_per_s) const noexcept {
    return u_.mass_to_lattice(kg_per_s) * u_.time_step();
  }
  [[nodiscard]] double damping_to_physical(double c) const noexcept {
    return u_.mass_to_physical(c) / u_.time_step();
  }
  /// F_bar = F / (rho c^2 h^2) (a force on a particle [N], e.g. contact or magnetic)
  [[nodiscard]] double force_to_lattice(double newtons) const noexcept {
    return u_.force_to_lattice(newtons);
  }
  [[nodiscard]] double force_to_physical(double f) const noexcept { return u_.force_to_physical(f); }
  /// T_bar = T / (rho c^2 h^3)
  [[nodiscard]] double torque_to_lattice(double n_m) const noexcept { return u_.torque_to_lattice(n_m); }
  [[nodiscard]] double torque_to_physical(double t) const noexcept { return u_.torque_to_physical(t); }
  /// u_bar' = u' / c
  [[nodiscard]] double velocity_to_lattice(double m_per_s) const noexcept {
    return u_.velocity_to_lattice(m_per_s);
  }
  [[nodiscard]] double velocity_to_physical(double v) const noexcept { return u_.velocity_to_physical(v); }
  /// w_bar = w dt
  [[nodiscard]] double angular_velocity_to_lattice(double rad_per_s) const noexcept {
    return u_.rate_to_lattice(rad_per_s);
  }
  [[nodiscard]] double angular_velocity_to_physical(double w) const noexcept {
    return u_.rate_to_physical(w);
  }
  /// Position: x_bar = x / h (measured from the lattice origin; see coupling/solid_fraction.hpp).
  [[nodiscard]] double length_to_lattice(double m) const noexcept { return u_.length_to_lattice(m); }
  [[nodiscard]] double length_to_physical(double l) const noexcept { return u_.length_to_physical(l); }
  /// Time step: dt_bar = dt_s / dt (a DEM sub-step in fluid steps, 1/n_s when subcycling).
  [[nodiscard]] double time_to_lattice(double s) const noexcept { return u_.time_to_lattice(s); }
  [[nodiscard]] double time_to_physical(double t) const noexcept { return u_.time_to_physical(t); }

 private:
  unit_converter u_;
};

}  // namespace mrfluid
