// The contract of a magnetic model (policy of the DEM and coupled steppers).
//
// A magnetic model turns particle positions into dipole moments and magnetic forces in two
// steps, called in this order once per force evaluation, after the neighbour search:
//
//   1. report = model.update_moments(particles, box, pairs)
//        writes particles.moment [A m^2]. fixed_dipole: m_i = C_p,i H0. mutual_dipole: solves the
//        mutual system (Eqs. 2.22-2.24) with its solver policy, warm-started from the moments
//        already in particles.moment. The returned magnetic_report carries the iterations, the
//        final relative residual and whether a fall-back solver was used.
//   2. model.accumulate_forces(particles, box, pairs)
//        ADDS the magnetic forces [N] of every pair closer than the cutoff to particles.force
//        (never clears it: contact and hydrodynamic forces share the array).
//
// plus, for tests and observers,
//   model.cutoff(particles)          the range r_c [m] the neighbour search must cover;
//   model.energy(particles, box, pairs)  the pair interaction energy sum -mu_f m_j . H_i [J] of
//                                    the current moments (for fixed dipoles, F = -grad energy).
//
// `pairs` is a list of index_pair (i < j, each pair once), e.g. from cell_list::find_pairs with a
// range >= cutoff (a Verlet skin is fine: the model drops pairs with r >= r_c itself). Distances
// are minimum images of the periodic_box, so r_c <= L/2 along periodic axes is required (checked).
//
// Any model with a moment-update step and a force accumulation over pairs within a cutoff fits:
// a cutoff-tabulated model (exact two-sphere forces from a table) updates its moments like the
// fixed or mutual model and accumulates tabulated pair forces in step 2.
#pragma once

#include <concepts>
#include <span>
#include <utility>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

/// What one moment update did (the fixed model: 0 iterations, residual 0).
struct magnetic_report {
  int iterations = 0;           ///< solver iterations of this update (of the primary solver)
  double residual = 0.0;        ///< final relative residual ||b - A m|| / ||b|| of the moments kept
  bool converged = true;        ///< false never reaches the caller: a failed solve throws or falls back
  bool fell_back = false;       ///< the primary solver failed and the fall-back solver produced the moments
  const char* solver = "none";  ///< the solver that produced the moments
  const char* failure = "";     ///< why the primary solver failed (when fell_back)
};

template <class M>
concept MagneticModel = requires {
  { M::dimension } -> std::convertible_to<int>;
  typename M::real;
}
&&requires(M& m, const M& cm, particle_set<M::dimension, typename M::real>& p,
           const particle_set<M::dimension, typename M::real>& cp,
           const periodic_box<M::dimension, typename M::real>& box, std::span<const index_pair> pairs) {
  { cm.cutoff(cp) } -> std::convertible_to<typename M::real>;
  { m.update_moments(p, box, pairs) } -> std::same_as<magnetic_report>;
  { cm.accumulate_forces(p, box, pairs) } -> std::same_as<void>;
  { cm.energy(cp, box, pairs) } -> std::convertible_to<typename M::real>;
};

}  // namespace mrfluid
