// Hydrodynamic force and torque on each particle from the PSM solid collision term (seed Eq. 3.13).
//
// lbm/psm.hpp leaves in every coverage entry (node n, particle p) the force F_np = -sum_i B_p
// Omega_i^p c_i that the fluid at node n exerted on p during the last collision. Here they are
// summed per particle,
//
//   F_p = sum_n F_np,        T_p = sum_n (x_n - X_p) x F_np,
//
// in lattice units (force rho h^4/dt^2 in 3D; per unit depth, rho h^3/dt^2, in 2D). The torque arm
// is the node position relative to the particle centre in the image the overlap was found in, so it
// is right across periodic edges. The seed's quasi-3D force on a sphere is F = 2R F' (its Eq. 3.13,
// factor 2R c h): coupling_units<2>::hydrodynamic_force_to_particle applies it, and
// add_hydrodynamic_loads below does the whole conversion to SI.
//
// Each particle receives exactly its share of a shared cell: the per-entry forces already carry the
// shares B_p = B gamma_p / sum gamma (coupling/solid_fraction.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/coupling/coupling_units.hpp"
#include "mrfluid/coupling/hydrodynamic_loads.hpp"
#include "mrfluid/coupling/solid_fraction.hpp"

namespace mrfluid {

/// Sums the PSM entry forces of the last collision into per-particle force and torque, in the
/// map's fixed order (solid_coverage::reduce_per_particle), so the loads do not depend on the
/// thread count. `particles` must be the count the map was built for.
template <int Dim, class Real>
void sum_hydrodynamic_loads(const solid_coverage<Dim, Real>& coverage, std::size_t particles,
                            hydrodynamic_loads<Dim, Real>& out) {
  require(particles == coverage.particle_count() || coverage.entries().empty(), "particles", particles,
          "must be the number of particles the coverage map was built for (" +
              std::to_string(coverage.particle_count()) + ")");
  out.resize(particles);
  using load = typename hydrodynamic_loads<Dim, Real>::load;
  out.total.assign(particles, load{});
  coverage.reduce_per_particle(std::span<load>(out.total), out.partial, [](const auto& e) {
    if constexpr (Dim == 2) {
      return load{e.force, e.offset[0] * e.force[1] - e.offset[1] * e.force[0]};
    } else {
      return load{e.force, e.offset.cross(e.force)};
    }
  });
  for (std::size_t p = 0; p < coverage.particle_count(); ++p) {
    out.force[p] = out.total[p].force;
    out.torque[p] = out.total[p].torque;
  }
}

template <int Dim, class Real>
[[nodiscard]] hydrodynamic_loads<Dim, Real> sum_hydrodynamic_loads(const solid_coverage<Dim, Real>& coverage,
                                                                   std::size_t particles) {
  hydrodynamic_loads<Dim, Real> out;
  sum_hydrodynamic_loads(coverage, particles, out);
  return out;
}

/// Adds the hydrodynamic loads, converted to SI (2D: times the depth 2R of each sphere, seed Eq.
/// 3.13), to a particle_set-like object whose force, torque and radius are in SI units.
template <int Dim, class Real, class Particles>
void add_hydrodynamic_loads(const hydrodynamic_loads<Dim, Real>& loads, const coupling_units<Dim>& units,
                            Particles& particles) {
  require(loads.force.size() == particles.size(), "hydrodynamic loads", loads.force.size(),
          "one load per particle is needed");
  parallel_for(
      particles.size(),
      [&](std::size_t first, std::size_t last) {
        for (std::size_t p = first; p < last; ++p) {
          const double r = static_cast<double>(particles.radius[p]);
          const double fs = units.hydrodynamic_force_to_physical(1.0, r);
          const double ts = units.hydrodynamic_torque_to_physical(1.0, r);
          for (int a = 0; a < Dim; ++a) {
            particles.force[p][a] +=
                static_cast<typename Particles::real>(fs * static_cast<double>(loads.force[p][a]));
          }
          if constexpr (Dim == 2) {
            particles.torque[p] +=
                static_cast<typename Particles::real>(ts * static_cast<double>(loads.torque[p]));
          } else {
            for (int a = 0; a < 3; ++a) {
              particles.torque[p][a] +=
                  static_cast<typename Particles::real>(ts * static_cast<double>(loads.torque[p][a]));
            }
          }
        }
      },
      2048);
}

}  // namespace mrfluid
