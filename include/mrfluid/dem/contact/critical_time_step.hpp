// Critical time step of the explicit schemes (seed Eq. 2.10) and the seed's safety factor.
//
// For a linear oscillator m x'' + c x' + k x = 0 integrated by central differences the step is
// stable for  Δt < Δt_cr = (2/ω)(sqrt(1 + ζ²) - ζ),  ω = sqrt(k/m), ζ = c / (2 sqrt(k m))
// (Belytschko & Hughes; ζ = 0 gives Eq. 2.10, Δt_cr = 2/ω_max). A contact network's highest
// eigenfrequency is bounded by that of its stiffest single contact, taken here as:
//   - linear spring-dashpot: k / m* with the smallest effective mass;
//   - Hertz: the tangent stiffness S_n = 2 E* sqrt(R* δ) at a characteristic overlap δ (the
//     law is nonlinear: the bound holds while overlaps stay below δ; dem_system re-evaluates it
//     with the largest overlap seen);
//   - a frictional law (dem/contact/frictional.hpp): the smallest of its normal, tangential and
//     rolling steps (the law's critical_time_step).
// Over a polydisperse set the bound uses R* <= R_max / 2 and m* >= m_min / 2 for pairs, and
// R* = R_i <= R_max, m* = m_i >= m_min for walls, which is exact for a monodisperse set.
// The seed asks for no more than 0.1 of Eq. 2.10 (`default_safety_factor`), because an impact
// system is nonlinear; a step above Δt_cr itself is refused by dem_system unless allowed.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

/// The seed's safety factor (Sec. 2.2): use at most 0.1 of the critical step.
inline constexpr double default_safety_factor = 0.1;

/// Δt_cr = (2/ω)(sqrt(1 + ζ²) - ζ) for stiffness k, mass m, damping coefficient c >= 0.
template <class Real>
[[nodiscard]] Real critical_time_step(Real stiffness, Real mass, Real damping = Real(0)) {
  require(stiffness > Real(0), "critical_time_step.stiffness", stiffness, "must be positive");
  require(mass > Real(0), "critical_time_step.mass", mass, "must be positive");
  require(damping >= Real(0), "critical_time_step.damping", damping, "must be non-negative");
  const Real omega = std::sqrt(stiffness / mass);
  const Real zeta = damping / (Real(2) * std::sqrt(stiffness * mass));
  return Real(2) / omega * (std::sqrt(Real(1) + zeta * zeta) - zeta);
}

/// The critical step of one contact with a law at overlap δ (for the linear law any δ).
template <ContactLaw Law>
[[nodiscard]] typename Law::real critical_time_step(const Law& law, typename Law::real effective_radius,
                                                    typename Law::real effective_mass,
                                                    typename Law::real characteristic_overlap) {
  using Real = typename Law::real;
  require(characteristic_overlap > Real(0), "characteristic_overlap", characteristic_overlap,
          "must be positive");
  const contact_geometry<Real> g{characteristic_overlap, Real(0), effective_radius, effective_mass};
  if constexpr (requires { law.critical_time_step(g); }) {
    return law.critical_time_step(g);  // a frictional law: its tangential and rolling springs too
  } else {
    return critical_time_step(law.stiffness(g), effective_mass, law.damping(g));
  }
}

/// The smallest critical step over the contacts a particle set can form: pairs under
/// `pair_law` and, when `wall_law` is non-null, particle-wall contacts.
template <ContactLaw Law, int Dim, class Real>
[[nodiscard]] Real critical_time_step(const Law& pair_law, const Law* wall_law,
                                      const particle_set<Dim, Real>& p, Real characteristic_overlap) {
  require(!p.empty(), "critical_time_step.particles", p.size(), "must not be empty");
  const Real r_max = *std::max_element(p.radius.begin(), p.radius.end());
  const Real m_min = *std::min_element(p.mass.begin(), p.mass.end());
  Real dt = critical_time_step(pair_law, Real(0.5) * r_max, Real(0.5) * m_min, characteristic_overlap);
  if (wall_law != nullptr)
    dt = std::min(dt, critical_time_step(*wall_law, r_max, m_min, characteristic_overlap));
  return dt;
}

/// Refuses dt > dt_cr (invalid_parameter naming both) unless `allow_above_critical`; dt must be
/// positive and finite in any case.
template <class Real>
void check_time_step(Real dt, Real dt_cr, bool allow_above_critical = false) {
  require(dt > Real(0) && std::isfinite(dt), "dt", dt, "must be positive and finite");
  if (!allow_above_critical && dt > dt_cr) {
    throw_invalid("dt", dt,
                  "exceeds the critical time step dt_cr = " + detail::to_text(dt_cr) +
                      " of seed Eq. 2.10 (the seed recommends at most " +
                      detail::to_text(default_safety_factor) +
                      " dt_cr); set allow_above_critical_time_step to run anyway");
  }
}

}  // namespace mrfluid
