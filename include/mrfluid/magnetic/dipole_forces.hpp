// Shared by the point-dipole models: their common parameters (magnetics and cutoff), the cutoff's
// check against the box, and the force and energy loops (dem/pair_loop.hpp with the dipole
// evaluator of dipole.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/magnetic_properties.hpp"

namespace mrfluid {

/// The parameters every magnetic model shares (fixed_dipole's are exactly these; mutual_dipole
/// and cutoff_tabulated add their own): the magnetics and the interaction range r_c.
template <int Dim, class Real = double>
struct magnetic_model_params {
  magnetic_properties<Dim, Real> magnetic{};
  Real cutoff_radii = 4;  ///< r_c in units of the largest radius (Eq. 2.21), when cutoff == 0
  Real cutoff = 0;        ///< absolute r_c [m]; overrides cutoff_radii when > 0

  /// r_c: `cutoff` when > 0, else `cutoff_radii` times the largest particle radius (Eq. 2.21: 4 R).
  [[nodiscard]] Real cutoff_for(const particle_set<Dim, Real>& p) const {
    if (cutoff > Real(0)) return cutoff;
    Real rmax = 0;
    for (Real r : p.radius) rmax = std::max(rmax, r);
    return cutoff_radii * rmax;
  }

  /// Throws invalid_parameter naming the first bad value (`who`.cutoff, `who`.cutoff_radii).
  void validate(const char* who) const {
    magnetic.validate();
    require(cutoff >= Real(0), std::string(who) + ".cutoff", cutoff, "must be >= 0");
    require(cutoff_radii > Real(0), std::string(who) + ".cutoff_radii", cutoff_radii, "must be positive");
    // below the contact distance 2R no pair of touching spheres interacts: the model would be inert
    require(cutoff_radii >= Real(2) && std::isfinite(cutoff_radii), std::string(who) + ".cutoff_radii",
            cutoff_radii, "must be at least 2 (the contact distance 2R) and finite");
    require(std::isfinite(cutoff), std::string(who) + ".cutoff", cutoff, "must be finite");
  }
};

}  // namespace mrfluid

namespace mrfluid::detail {

template <int Dim, class Real>
void require_cutoff_fits(const periodic_box<Dim, Real>& box, Real cutoff) {
  for (int a = 0; a < Dim; ++a) {
    if (box.periodic(a)) {
      require(cutoff <= Real(0.5) * box.length()[a], "magnetic.cutoff", cutoff,
              "must be at most half the periodic box length along axis " + std::to_string(a) +
                  " (minimum image)");
    }
  }
}

/// Throws invalid_parameter unless 0 < switch_start <= 1 (`who`.switch_start).
template <class Real>
void require_switch_start(const char* who, Real switch_start) {
  require(switch_start > Real(0) && switch_start <= Real(1), std::string(who) + ".switch_start", switch_start,
          "must be in (0, 1]: the fraction of the cutoff where the smooth switch begins (1: a sharp cutoff)");
}

/// The pair forces, cut off sharply at `cutoff`, or switched off smoothly from switch_start * cutoff
/// (dipole::smooth_switch) when switch_start < 1; the sharp loop is the one without the switch.
template <int Dim, class Real>
void accumulate_dipole_forces(Real mu_f, particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                              std::span<const index_pair> pairs, Real cutoff, Real switch_start = 1) {
  if (switch_start < Real(1)) {
    const dipole::switched_pair_evaluator<Dim, Real> f{
        mu_f, p.moment.data(), {switch_start * cutoff, cutoff}};
    pair_loop(pairs, p, box, f, cutoff);
  } else {
    pair_loop(pairs, p, box, dipole::pair_evaluator<Dim, Real>{mu_f, p.moment.data()}, cutoff);
  }
}

template <int Dim, class Real>
Real dipole_energy(Real mu_f, const particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                   std::span<const index_pair> pairs, Real cutoff, Real switch_start = 1) {
  Real u = 0;
  const auto* m = p.moment.data();
  const bool switched = switch_start < Real(1);
  const dipole::smooth_switch<Real> sw(switched ? switch_start * cutoff : Real(0), cutoff);
  pair_loop(
      pairs, p, box,
      [&](std::uint32_t i, std::uint32_t j, const Eigen::Matrix<Real, Dim, 1>& d, Real) {
        u +=
            switched ? dipole::switched_energy(mu_f, m[i], m[j], d, sw) : dipole::energy(mu_f, m[i], m[j], d);
      },
      cutoff);
  return u;
}

}  // namespace mrfluid::detail
