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
//
// A frictional law (dem/contact/frictional.hpp) is a ContactLaw for its normal part and, in
// addition, a FrictionalContactLaw: it also receives the relative motion at the contact point and
// the contact's history (its tangential and rolling springs), and returns a force vector and the
// torques on both bodies. The drivers select the frictional path at compile time, so a normal-only
// law pays nothing for friction.
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <type_traits>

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

/// The springs one frictional contact carries from step to step (dem/contact_history.hpp): the
/// tangential displacement ξ of body i relative to body j at the contact point (in the tangent
/// plane) and the relative rolling angle θ (2D: a scalar about z; 3D: a vector in the tangent plane).
template <int Dim, class Real>
struct contact_spring {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using angular_vector = std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>;
  vector tangential = vector::Zero();
  angular_vector rolling = zero_rolling();

  static angular_vector zero_rolling() noexcept {
    if constexpr (Dim == 2) {
      return Real(0);
    } else {
      return angular_vector::Zero();
    }
  }
};

/// The kinematics of one frictional contact, built by the driver: the normal problem, the unit
/// normal n from body i to body j, the lever arms from each centre to the contact point and the
/// relative velocities there (body i relative to body j).
template <int Dim, class Real>
struct contact_state {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using angular_vector = std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>;
  contact_geometry<Real> normal_problem;
  vector normal;                     ///< n, unit, from i to j
  Real lever_i;                      ///< |contact point - x_i| (R_i - δ/2 for a pair, R_i - δ for a wall)
  Real lever_j;                      ///< |contact point - x_j| (0 for a wall)
  vector contact_velocity;           ///< v_i - v_j + ω_i × (l_i n) + ω_j × (l_j n)
  angular_vector relative_rotation;  ///< ω_i - ω_j
};

/// What a frictional law returns for one contact.
template <int Dim, class Real>
struct contact_response {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using angular_vector = std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>;
  vector force;             ///< on i (j receives -force)
  angular_vector torque_i;  ///< on i
  angular_vector torque_j;  ///< on j
  Real slip_work;           ///< energy the Coulomb and rolling limits dissipated in this step [J]
};

template <class L, int Dim>
concept FrictionalContactLawIn = ContactLaw<L> &&
    requires(const L& law, const contact_state<Dim, typename L::real>& c,
             contact_spring<Dim, typename L::real>& s, typename L::real dt) {
  { law.respond(c, s, dt) }
  noexcept->std::same_as<contact_response<Dim, typename L::real>>;
  { law.spring_energy(c.normal_problem, s) }
  noexcept->std::same_as<typename L::real>;
  { law.critical_time_step(c.normal_problem) } -> std::same_as<typename L::real>;
};

/// A frictional law usable in 2D and 3D.
template <class L>
concept FrictionalContactLaw = FrictionalContactLawIn<L, 2> && FrictionalContactLawIn<L, 3>;

}  // namespace mrfluid
