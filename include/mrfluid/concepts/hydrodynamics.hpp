// The contract of a hydrodynamics policy: how the fluid acts on the particles.
//
//   h.add_forces(particles)   ADDS the hydrodynamic force [N] and torque [N m] on every particle
//                             to particles.force / particles.torque (never clears them).
//
// Two families fit: a resolved fluid (the PSM lattice Boltzmann coupling, which also needs the
// fluid step) and a free-draining model (hydrodynamics/stokes_drag.hpp: 6 pi eta R (u - v), no fluid
// lattice, no hydrodynamic interaction between particles). A policy that also exposes
// translational_coefficient(R) (the drag coefficient gamma, F = -gamma v) can serve as the
// mobility of the overdamped integrator (integrate/overdamped.hpp), which then replaces add_forces.
#pragma once

#include <concepts>

namespace mrfluid {

template <class H, class Particles>
concept Hydrodynamics = requires(const H& h, Particles& particles) {
  { h.add_forces(particles) } -> std::same_as<void>;
};

/// A hydrodynamics policy with a scalar translational and rotational drag coefficient per radius.
template <class H>
concept LinearDrag = requires(const H& h, typename H::real R) {
  { h.translational_coefficient(R) } -> std::convertible_to<typename H::real>;
  { h.rotational_coefficient(R) } -> std::convertible_to<typename H::real>;
};

}  // namespace mrfluid
