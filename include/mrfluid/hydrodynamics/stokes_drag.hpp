// Free-draining hydrodynamics: every particle feels the Stokes drag of an isolated sphere in a
// quiescent (or uniformly moving) Newtonian fluid,
//     F = -6 pi eta R (v - u),   T = -8 pi eta R^3 omega,
// and nothing else: no fluid lattice, no hydrodynamic interaction between particles (no
// lubrication, no screening). "Model no more than a scene needs": chain formation at Re << 1 is,
// to first order, magnetic attraction against this drag. In 2D scenes the particles are spheres
// in a 3D fluid (the drag of a sphere is used; the seed's 2D lattice Boltzmann fluid is a fluid of
// cylinders, see docs/chain_formation.md).
//
// Use either as a force (add_forces, with an inertial integrator: the damping time
// m / (6 pi eta R) is then the step limit, 35 ns for the seed's iron particles) or as the mobility
// of the overdamped integrator (integrate/overdamped.hpp), which needs no inertial step.
#pragma once

#include <cmath>
#include <numbers>
#include <type_traits>

#include "mrfluid/concepts/hydrodynamics.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

template <class Real = double>
class stokes_drag {
 public:
  using real = Real;
  struct params {
    Real viscosity = Real(0.1);  ///< dynamic viscosity eta [Pa s]
  };

  stokes_drag() = default;
  explicit stokes_drag(const params& p) : prm_(p) {
    require(std::isfinite(p.viscosity) && p.viscosity > Real(0), "stokes_drag.viscosity", p.viscosity,
            "must be positive and finite");
  }

  [[nodiscard]] Real viscosity() const noexcept { return prm_.viscosity; }
  /// gamma = 6 pi eta R [kg/s].
  [[nodiscard]] Real translational_coefficient(Real R) const noexcept {
    return Real(6) * std::numbers::pi_v<Real> * prm_.viscosity * R;
  }
  /// gamma_r = 8 pi eta R^3 [kg m^2/s].
  [[nodiscard]] Real rotational_coefficient(Real R) const noexcept {
    return Real(8) * std::numbers::pi_v<Real> * prm_.viscosity * R * R * R;
  }
  /// The inertial response time m / gamma of particle i [s]: the time its velocity takes to relax
  /// to the fluid's (not the lattice BGK relaxation time tau, which is dimensionless).
  template <int Dim>
  [[nodiscard]] Real response_time(const particle_set<Dim, Real>& p, std::size_t i) const {
    return p.mass[i] / translational_coefficient(p.radius[i]);
  }
  /// Deprecated name of response_time().
  template <int Dim>
  [[nodiscard, deprecated("use response_time()")]] Real relaxation_time(const particle_set<Dim, Real>& p,
                                                                        std::size_t i) const {
    return response_time(p, i);
  }

  /// Adds -gamma v and -gamma_r omega (quiescent fluid).
  template <int Dim>
  void add_forces(particle_set<Dim, Real>& p) const {
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.force[i] -= translational_coefficient(p.radius[i]) * p.velocity[i];
      p.torque[i] -= rotational_coefficient(p.radius[i]) * p.omega[i];
    }
  }

 private:
  params prm_{};
};

}  // namespace mrfluid
