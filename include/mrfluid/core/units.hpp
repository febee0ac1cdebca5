// Physical <-> lattice units for the lattice Boltzmann fluid (seed Eq. 3.10).
//
// The lattice works in units where the lattice spacing h, the time step dt and the reference
// fluid density rho are 1. The three scales fix every other unit:
//
//   length  h          [m]        time  dt      [s]         mass  rho h^3   [kg]
//   velocity h/dt = c  [m/s]      acceleration h/dt^2       [m/s^2]
//   force  rho h^4/dt^2 [N]       force per length rho h^3/dt^2 [N/m]
//   force per area = stress = pressure  rho h^2/dt^2 [Pa]   force per volume rho h/dt^2 [N/m^3]
//   kinematic viscosity h^2/dt [m^2/s]                      dynamic viscosity rho h^2/dt [Pa s]
//
// The relaxation time tau and the kinematic viscosity are tied by seed Eq. 3.10,
//   nu = c_s^2 (tau - 1/2) h^2/dt,  c_s^2 = 1/3 (lattice units),  c = h/dt,
// so choosing (h, tau, nu, rho) fixes dt = (tau - 1/2) h^2 / (3 nu).
//
// In 2D the populations are per unit depth: a force summed over a 2D lattice (momentum exchange,
// wall shear force) is a force per unit length, convert it with force_per_length_to_physical; a
// stress is force_per_area in 3D and in 2D alike. The conversions are plain double: they run once
// while a scene is set up, never inside a step; cast the result to the lattice's float type.
#pragma once

#include <cmath>
#include <string>
#include <utility>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// Explicit conversion between physical (SI) and lattice units, from (h, tau, nu, rho).
///
/// Every conversion names the dimension it converts: `velocity_to_lattice(u)` takes m/s and
/// returns lattice velocity (h/dt units); `velocity_to_physical(u)` does the reverse.
class unit_converter {
 public:
  /// Lattice speed of sound squared, in lattice units (D2Q9, D3Q19).
  static constexpr double cs2 = 1.0 / 3.0;

  /// lattice_spacing h [m] > 0, relaxation_time tau > 1/2, kinematic_viscosity nu [m^2/s] > 0,
  /// density rho [kg/m^3] > 0. The time step follows from Eq. 3.10: dt = (tau - 1/2) h^2 / (3 nu).
  unit_converter(double lattice_spacing, double relaxation_time, double kinematic_viscosity, double density)
      : h_(lattice_spacing), tau_(relaxation_time), nu_(kinematic_viscosity), rho_(density) {
    require(std::isfinite(h_) && h_ > 0.0, "lattice_spacing", h_, "must be positive and finite [m]");
    require(std::isfinite(tau_) && tau_ > 0.5, "relaxation_time", tau_,
            "must be > 0.5 (tau <= 0.5 gives zero or negative viscosity, Eq. 3.10)");
    require(std::isfinite(nu_) && nu_ > 0.0, "kinematic_viscosity", nu_,
            "must be positive and finite [m^2/s]");
    require(std::isfinite(rho_) && rho_ > 0.0, "density", rho_, "must be positive and finite [kg/m^3]");
    dt_ = (tau_ - 0.5) * h_ * h_ / (3.0 * nu_);
    // The inputs can each be fine and still give a time step or a unit that underflows to zero
    // or overflows: every derived scale is checked, naming the inputs it comes from.
    const std::string inputs =
        "(from lattice_spacing = " + detail::to_text(h_) + ", relaxation_time = " + detail::to_text(tau_) +
        ", kinematic_viscosity = " + detail::to_text(nu_) + ", density = " + detail::to_text(rho_) + ")";
    require(std::isfinite(dt_) && dt_ > 0.0, "time step dt = (tau - 1/2) h^2 / (3 nu)", dt_,
            "must be positive and finite " + inputs);
    require(std::isfinite(h_ / dt_) && h_ / dt_ > 0.0, "lattice speed h/dt", h_ / dt_,
            "must be positive and finite " + inputs);
    for (const auto& [name, value] : {std::pair<const char*, double>{"mass unit rho h^3", mass_unit()},
                                      {"force unit rho h^4/dt^2", force_unit()},
                                      {"stress unit rho h^2/dt^2", stress_unit()}}) {
      require(std::isfinite(value) && value > 0.0, name, value, "must be positive and finite " + inputs);
    }
  }

  /// The converter for a chosen time step dt [s] instead of tau: tau = 1/2 + 3 nu dt / h^2.
  [[nodiscard]] static unit_converter from_time_step(double lattice_spacing, double time_step,
                                                     double kinematic_viscosity, double density) {
    require(std::isfinite(lattice_spacing) && lattice_spacing > 0.0, "lattice_spacing", lattice_spacing,
            "must be positive and finite [m]");
    require(std::isfinite(time_step) && time_step > 0.0, "time_step", time_step,
            "must be positive and finite [s]");
    require(std::isfinite(kinematic_viscosity) && kinematic_viscosity > 0.0, "kinematic_viscosity",
            kinematic_viscosity, "must be positive and finite [m^2/s]");
    const double tau = 0.5 + 3.0 * kinematic_viscosity * time_step / (lattice_spacing * lattice_spacing);
    require(std::isfinite(tau) && tau > 0.5, "time_step", time_step,
            "gives the relaxation time tau = 1/2 + 3 nu dt / h^2 = " + detail::to_text(tau) +
                ", which must be finite and > 1/2 (lattice_spacing = " + detail::to_text(lattice_spacing) +
                ", kinematic_viscosity = " + detail::to_text(kinematic_viscosity) + ")");
    return unit_converter(lattice_spacing, tau, kinematic_viscosity, density);
  }

  // ---- the scales ----------------------------------------------------------------------------
  [[nodiscard]] double lattice_spacing() const noexcept { return h_; }  ///< h [m]
  [[nodiscard]] double time_step() const noexcept { return dt_; }       ///< dt [s]
  [[nodiscard]] double tau() const noexcept { return tau_; }  ///< BGK relaxation time tau [-] (lattice units)
  /// Deprecated name of tau().
  [[nodiscard, deprecated("use tau()")]] double relaxation_time() const noexcept { return tau_; }
  [[nodiscard]] double density() const noexcept { return rho_; }                  ///< rho [kg/m^3]
  [[nodiscard]] double kinematic_viscosity() const noexcept { return nu_; }       ///< nu [m^2/s]
  [[nodiscard]] double dynamic_viscosity() const noexcept { return rho_ * nu_; }  ///< eta [Pa s]
  /// c = h/dt [m/s] (seed, after Eq. 3.2).
  [[nodiscard]] double lattice_speed() const noexcept { return h_ / dt_; }
  /// c_s = c/sqrt(3) [m/s] (seed Eq. 3.9).
  [[nodiscard]] double speed_of_sound() const noexcept { return lattice_speed() * std::sqrt(cs2); }
  /// nu in lattice units, c_s^2 (tau - 1/2).
  [[nodiscard]] double lattice_viscosity() const noexcept { return cs2 * (tau_ - 0.5); }

  // ---- conversions: X_to_lattice takes SI, X_to_physical returns SI ---------------------------
  [[nodiscard]] double length_to_lattice(double metres) const noexcept { return metres / h_; }
  [[nodiscard]] double length_to_physical(double lattice) const noexcept { return lattice * h_; }

  [[nodiscard]] double time_to_lattice(double seconds) const noexcept { return seconds / dt_; }
  [[nodiscard]] double time_to_physical(double lattice) const noexcept { return lattice * dt_; }

  /// [m/s] <-> [h/dt]
  [[nodiscard]] double velocity_to_lattice(double m_per_s) const noexcept { return m_per_s * dt_ / h_; }
  [[nodiscard]] double velocity_to_physical(double lattice) const noexcept { return lattice * h_ / dt_; }

  /// [1/s] <-> [1/dt] (shear rate, frequency)
  [[nodiscard]] double rate_to_lattice(double per_s) const noexcept { return per_s * dt_; }
  [[nodiscard]] double rate_to_physical(double lattice) const noexcept { return lattice / dt_; }

  /// Acceleration, body force per unit mass [m/s^2] <-> [h/dt^2]
  [[nodiscard]] double acceleration_to_lattice(double m_per_s2) const noexcept {
    return m_per_s2 * dt_ * dt_ / h_;
  }
  [[nodiscard]] double acceleration_to_physical(double lattice) const noexcept {
    return lattice * h_ / (dt_ * dt_);
  }

  /// Density [kg/m^3] <-> [rho]
  [[nodiscard]] double density_to_lattice(double kg_per_m3) const noexcept { return kg_per_m3 / rho_; }
  [[nodiscard]] double density_to_physical(double lattice) const noexcept { return lattice * rho_; }

  /// Mass [kg] <-> [rho h^3]
  [[nodiscard]] double mass_to_lattice(double kg) const noexcept { return kg / mass_unit(); }
  [[nodiscard]] double mass_to_physical(double lattice) const noexcept { return lattice * mass_unit(); }

  /// Force [N] <-> [rho h^4/dt^2] (3D)
  [[nodiscard]] double force_to_lattice(double newtons) const noexcept { return newtons / force_unit(); }
  [[nodiscard]] double force_to_physical(double lattice) const noexcept { return lattice * force_unit(); }

  /// Force per unit length [N/m] <-> [rho h^3/dt^2] (2D forces are per unit depth)
  [[nodiscard]] double force_per_length_to_lattice(double n_per_m) const noexcept {
    return n_per_m / (force_unit() / h_);
  }
  [[nodiscard]] double force_per_length_to_physical(double lattice) const noexcept {
    return lattice * force_unit() / h_;
  }

  /// Force per unit area [N/m^2] <-> [rho h^2/dt^2]; the same unit as stress and pressure.
  [[nodiscard]] double force_per_area_to_lattice(double pascals) const noexcept {
    return pascals / stress_unit();
  }
  [[nodiscard]] double force_per_area_to_physical(double lattice) const noexcept {
    return lattice * stress_unit();
  }
  /// Stress or pressure [Pa] <-> [rho h^2/dt^2]
  [[nodiscard]] double stress_to_lattice(double pascals) const noexcept { return pascals / stress_unit(); }
  [[nodiscard]] double stress_to_physical(double lattice) const noexcept { return lattice * stress_unit(); }

  /// Force per unit volume, body force density [N/m^3] <-> [rho h/dt^2]
  [[nodiscard]] double force_per_volume_to_lattice(double n_per_m3) const noexcept {
    return n_per_m3 / (stress_unit() / h_);
  }
  [[nodiscard]] double force_per_volume_to_physical(double lattice) const noexcept {
    return lattice * stress_unit() / h_;
  }

  /// Kinematic viscosity [m^2/s] <-> [h^2/dt]
  [[nodiscard]] double kinematic_viscosity_to_lattice(double m2_per_s) const noexcept {
    return m2_per_s * dt_ / (h_ * h_);
  }
  [[nodiscard]] double kinematic_viscosity_to_physical(double lattice) const noexcept {
    return lattice * h_ * h_ / dt_;
  }

  /// Dynamic viscosity [Pa s] <-> [rho h^2/dt]
  [[nodiscard]] double dynamic_viscosity_to_lattice(double pa_s) const noexcept {
    return pa_s * dt_ / (rho_ * h_ * h_);
  }
  [[nodiscard]] double dynamic_viscosity_to_physical(double lattice) const noexcept {
    return lattice * rho_ * h_ * h_ / dt_;
  }

  /// Torque, energy [N m] <-> [rho h^5/dt^2] (3D)
  [[nodiscard]] double torque_to_lattice(double newton_metres) const noexcept {
    return newton_metres / (force_unit() * h_);
  }
  [[nodiscard]] double torque_to_physical(double lattice) const noexcept {
    return lattice * force_unit() * h_;
  }

  // ---- dimensionless groups --------------------------------------------------------------------
  /// Mach number of a physical speed [m/s]: u / c_s = u / (c sqrt(1/3)).
  [[nodiscard]] double mach_number(double m_per_s) const noexcept {
    return std::abs(m_per_s) / speed_of_sound();
  }
  /// Mach number of a lattice speed: u_lattice / sqrt(1/3).
  [[nodiscard]] double mach_number_lattice(double lattice) const noexcept {
    return std::abs(lattice) / std::sqrt(cs2);
  }
  /// Reynolds number U L / nu of a physical speed [m/s] and length [m].
  [[nodiscard]] double reynolds_number(double m_per_s, double metres) const noexcept {
    return std::abs(m_per_s) * metres / nu_;
  }
  /// Reynolds number of a lattice speed and a lattice length: U L / (c_s^2 (tau - 1/2)).
  [[nodiscard]] double reynolds_number_lattice(double speed, double length) const noexcept {
    return std::abs(speed) * length / lattice_viscosity();
  }

 private:
  [[nodiscard]] double mass_unit() const noexcept { return rho_ * h_ * h_ * h_; }
  [[nodiscard]] double force_unit() const noexcept { return rho_ * h_ * h_ * h_ * h_ / (dt_ * dt_); }
  [[nodiscard]] double stress_unit() const noexcept { return rho_ * h_ * h_ / (dt_ * dt_); }

  double h_;
  double tau_;
  double nu_;
  double rho_;
  double dt_ = 0.0;
};

}  // namespace mrfluid
