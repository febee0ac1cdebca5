// The Integrator concept: a time-stepping policy for particle_set, split around the force
// computation so a driver can put any force evaluation (contacts, magnetism, fixed hydrodynamic
// forces of a fluid step during DEM subcycling) in between:
//
//     integrator.pre_force(particles, dt);   // advance positions to t + dt (and what it needs)
//     particles.clear_forces(); ...forces and torques at t + dt...;
//     integrator.post_force(particles, dt);  // finish the step with the new forces
//
// Contract
//  - Before the first step particles.force / torque hold the forces at the initial state (the
//    driver evaluates them once); every later pre_force finds the forces of the previous
//    post_force still there.
//  - dt may change from step to step (variable time steps).
//  - reset() forgets any history (previous step, start-up done) so the next step is a starting
//    step again, e.g. after the driver has overwritten velocities.
//  - Positions are not wrapped into the box: the driver does that.
//  - Translational and rotational degrees of freedom: velocity/omega, force/torque,
//    mass/inertia, damping/angular_damping (C_d of seed Eq. 2.1).
// An overdamped policy fits too: nothing in pre_force, x += dt F / γ in post_force.
#pragma once

#include <concepts>

namespace mrfluid {

template <class I, class Particles>
concept Integrator = requires(I& integrator, Particles& particles, typename Particles::real dt) {
  { integrator.pre_force(particles, dt) } -> std::same_as<void>;
  { integrator.post_force(particles, dt) } -> std::same_as<void>;
  { integrator.reset() } -> std::same_as<void>;
};

}  // namespace mrfluid
