// The "nothing" policies of the coupled stepper: a scene that needs no fluid lattice, no
// particles, no magnetism or no hydrodynamics names one of these, and pays for nothing.
//
//   slot            choices
//   Lattice         D2Q9, D3Q19, no_lattice<Dim>
//   Collision       bgk, psm<...>, no_collision (exactly when the lattice is no_lattice)
//   Contact         hertz<Real>, linear_spring_dashpot<Real>, no_particles
//   Magnetic        fixed_dipole, mutual_dipole, cutoff_tabulated, no_magnetism
//   Integrator      central_difference, velocity_verlet, overdamped<Drag>, no_integrator
//   Hydrodynamics   resolved_lattice (PSM), stokes_drag<Real> (free draining), no_hydrodynamics
#pragma once

#include <type_traits>

#include "mrfluid/lbm/psm.hpp"

namespace mrfluid {

/// A scene without a fluid lattice, in Dim dimensions.
template <int Dim>
struct no_lattice {
  static_assert(Dim == 2 || Dim == 3, "no_lattice: dimension must be 2 or 3");
  static constexpr int d = Dim;
};
/// The collision slot of a scene without a fluid lattice.
struct no_collision {};
/// The contact slot of a scene without particles (a pure fluid).
struct no_particles {};
/// The magnetic slot of a scene without magnetic forces.
struct no_magnetism {};
/// The integrator slot of a scene without particles.
struct no_integrator {};
/// The hydrodynamics slot of a scene whose particles feel no fluid.
struct no_hydrodynamics {};
/// Hydrodynamics resolved on the lattice: the PSM collision couples particles and fluid.
struct resolved_lattice {};

namespace detail {
template <class T>
inline constexpr bool is_no_lattice_v = false;
template <int Dim>
inline constexpr bool is_no_lattice_v<no_lattice<Dim>> = true;

template <class T>
inline constexpr bool is_psm_v = false;
template <class C, class W, class S>
inline constexpr bool is_psm_v<psm<C, W, S>> = true;

/// An empty stand-in for a component the scene does not have (distinct tags, so several absent
/// members of one class can share its address under [[no_unique_address]]).
template <int Tag = 0>
struct absent {};
}  // namespace detail

}  // namespace mrfluid
