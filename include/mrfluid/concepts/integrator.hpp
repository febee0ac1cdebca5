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
//
// Binding. A policy may be a configuration that the driver binds to its dimension and float type,
// like an allocator's rebind: when I::bound<Dim, Real> exists, dem_system<Dim, Law, I> holds a
// bound_integrator_t<I, Dim, Real> built from the I it is given (dem/respa.hpp); otherwise
// it holds I itself.
//
// Multiple time stepping (MultipleTimeStepIntegrator). A bound integrator that sub-steps the
// contact forces itself (r-RESPA, dem/respa.hpp) has, instead of the plain pre_force:
//     Real pre_force(particles, dt);         // opening kick with the slow forces; largest speed
//     advance_contacts(particles, pairs, box, walls, pair_law, wall_law, max_radius, dt, stats);
//     hold_contacts(particles);              // keep the initial contact forces apart
//     complete_initial_forces(particles);    // particles.force = slow + held contact forces
//     std::size_t substeps();                // contact sub-steps per step
// and its post_force closes the step with the slow forces alone (dem_system's phases call them).
#pragma once

#include <concepts>
#include <cstddef>

namespace mrfluid {

namespace detail {
template <class I, int Dim, class Real>
struct bound_integrator {
  using type = I;
};
template <class I, int Dim, class Real>
requires requires { typename I::template bound<Dim, Real>; }
struct bound_integrator<I, Dim, Real> {
  using type = typename I::template bound<Dim, Real>;
};
}  // namespace detail

/// The integrator a driver of dimension Dim and float type Real holds for the policy I.
template <class I, int Dim, class Real>
using bound_integrator_t = typename detail::bound_integrator<I, Dim, Real>::type;

template <class I, class Particles>
concept Integrator = requires(I& integrator, Particles& particles, typename Particles::real dt) {
  { integrator.pre_force(particles, dt) } -> std::same_as<void>;
  { integrator.post_force(particles, dt) } -> std::same_as<void>;
  { integrator.reset() } -> std::same_as<void>;
};

/// A bound integrator that sub-steps the contact forces itself (see the header comment).
template <class I, class Particles>
concept MultipleTimeStepIntegrator = requires(I& integrator, Particles& particles,
                                              typename Particles::real dt) {
  { integrator.pre_force(particles, dt) } -> std::same_as<typename Particles::real>;
  { integrator.post_force(particles, dt) } -> std::same_as<void>;
  { integrator.hold_contacts(particles) } -> std::same_as<void>;
  { integrator.complete_initial_forces(particles) } -> std::same_as<void>;
  { integrator.substeps() } -> std::convertible_to<std::size_t>;
  { integrator.reset() } -> std::same_as<void>;
};

/// What a DEM driver accepts: a plain or a multiple-time-step integrator.
template <class I, class Particles>
concept DemIntegrator = Integrator<I, Particles> || MultipleTimeStepIntegrator<I, Particles>;

}  // namespace mrfluid
