// Shared by the point-dipole models: the cutoff, its check against the box, and the force and
// energy loops (dem/pair_loop.hpp with the dipole evaluator of dipole.hpp).
#pragma once

#include <algorithm>
#include <span>
#include <string>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/magnetic/dipole.hpp"

namespace mrfluid::detail {

/// r_c: `absolute` when > 0, else `radii` times the largest particle radius (Eq. 2.21: 4 R).
template <int Dim, class Real>
Real dipole_cutoff(const particle_set<Dim, Real>& p, Real absolute, Real radii) {
  if (absolute > Real(0)) return absolute;
  Real rmax = 0;
  for (Real r : p.radius) rmax = std::max(rmax, r);
  return radii * rmax;
}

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

template <int Dim, class Real>
void accumulate_dipole_forces(Real mu_f, particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                              std::span<const index_pair> pairs, Real cutoff) {
  pair_loop(pairs, p, box, dipole::pair_evaluator<Dim, Real>{mu_f, p.moment.data()}, cutoff);
}

template <int Dim, class Real>
Real dipole_energy(Real mu_f, const particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                   std::span<const index_pair> pairs, Real cutoff) {
  Real u = 0;
  const auto* m = p.moment.data();
  pair_loop(
      pairs, p, box,
      [&](std::uint32_t i, std::uint32_t j, const Eigen::Matrix<Real, Dim, 1>& d, Real) {
        u += dipole::energy(mu_f, m[i], m[j], d);
      },
      cutoff);
  return u;
}

}  // namespace mrfluid::detail
