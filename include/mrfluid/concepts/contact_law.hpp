// The ContactLaw concept: a normal contact law is a small value type with a nested `params`
// aggregate and a pure per-contact force computed from the contact geometry alone.
//
// The geometry is that of two spheres (or a sphere and a flat wall: effective radius R and mass
// m of the particle), reduced to the one-dimensional normal problem
//     m* δ'' = -F(δ, δ'),   δ = R_i + R_j - |x_j - x_i| > 0,
// so a law never sees indices, positions or the box: the pair driver (dem/pair_loop.hpp) and the
// wall loop (dem/walls.hpp) build the geometry, the law returns the force magnitude.
//
// Requirements on a law L (value type, cheap to copy, no allocation):
//   typename L::real, typename L::params           the float type and the parameter aggregate
//   L(const L::params&)                            validates the parameters (invalid_parameter)
//   law.normal_force(g)      -> real  F >= 0 repulsive, along the line of centres (Eq. 2.11)
//   law.elastic_energy(g)    -> real  energy stored at overlap g.overlap (energy checks)
//   law.stiffness(g)         -> real  tangent stiffness dF/dδ at g.overlap (critical step, Eq. 2.10)
//   law.damping(g)           -> real  normal damping coefficient c (F_damp = c δ') at g
// All four are const and noexcept.
#pragma once

#include <concepts>

namespace mrfluid {

/// The normal contact problem of one pair (or particle and wall).
template <class Real>
struct contact_geometry {
  Real overlap;           ///< δ > 0 [m]
  Real approach_rate;     ///< δ' = -(v_j - v_i)·n, positive while the surfaces approach [m/s]
  Real effective_radius;  ///< R* = R_i R_j / (R_i + R_j); R_i for a wall [m]
  Real effective_mass;    ///< m* = m_i m_j / (m_i + m_j); m_i for a wall [kg]
};

template <class L>
concept ContactLaw = std::copy_constructible<L> && requires {
  typename L::real;
  typename L::params;
} && std::constructible_from<L, const typename L::params&> &&
    requires(const L& law, const contact_geometry<typename L::real>& g) {
  { law.normal_force(g) }
  noexcept->std::same_as<typename L::real>;
  { law.elastic_energy(g) }
  noexcept->std::same_as<typename L::real>;
  { law.stiffness(g) }
  noexcept->std::same_as<typename L::real>;
  { law.damping(g) }
  noexcept->std::same_as<typename L::real>;
};

}  // namespace mrfluid
