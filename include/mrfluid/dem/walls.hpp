// Flat walls: infinite planes with a rigid velocity (the moving top plate of a shear cell),
// contacting particles through the same normal contact laws as particle pairs.
//
// A wall is given by a point on it and the unit normal pointing into the domain. A particle of
// radius R at x overlaps it by δ = R - (x - point)·n; the contact is that of a sphere against an
// infinite, infinitely massive body: R* = R, m* = m, approach rate δ' = -(v - v_wall)·n. The
// force F n acts on the particle; -F n is accumulated in wall.force (reset every force
// evaluation) for observers (shear stress, normal load).
//
// Walls are meant for the non-periodic axes of a periodic_box (bottom and top plate with
// periodic left and right); the plane extends across periodic images.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
struct flat_wall {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  vector point;                      ///< a point on the plane [m]
  vector normal;                     ///< unit normal, pointing into the domain
  vector velocity = vector::Zero();  ///< rigid velocity [m/s]; moves `point` each step
  vector force = vector::Zero();     ///< force of the particles on the wall, last evaluation [N]

  /// Validated constructor: the normal is normalised; a zero or non-finite normal is rejected.
  static flat_wall make(const vector& point, const vector& normal, const vector& velocity = vector::Zero()) {
    const Real len = normal.norm();
    require(len > Real(0) && std::isfinite(len), "wall.normal", normal.transpose(),
            "must be non-zero and finite");
    require(point.allFinite(), "wall.point", point.transpose(), "must be finite");
    require(velocity.allFinite(), "wall.velocity", velocity.transpose(), "must be finite");
    return flat_wall{point, normal / len, velocity, vector::Zero()};
  }

  /// Signed distance of x from the plane (positive inside the domain).
  [[nodiscard]] Real distance(const vector& x) const noexcept { return (x - point).dot(normal); }
};

/// What one contact-force evaluation saw (used for the contact count and blow-up detection).
template <class Real>
struct contact_statistics {
  std::size_t contacts = 0;        ///< pair and wall contacts with δ > 0
  Real max_overlap_ratio = 0;      ///< max δ / min(R_i, R_j) (walls: δ / R_i)
  std::size_t worst_particle = 0;  ///< a particle of the contact with max_overlap_ratio
};

/// accumulate_wall_forces_of's record when nobody needs the single contacts.
struct no_wall_record {
  template <class Vector>
  void operator()(std::size_t, std::size_t, const Vector&) const noexcept {}
};

/// Adds the wall contact forces of the particles `index(0..count-1)` to particles.force with law
/// `law`; resets and accumulates wall.force, updating `stats`; touched(wall, particle, force on
/// it) for every contact, in particle order.
template <ContactLaw Law, int Dim, class Real, class Index, class Touched>
void accumulate_wall_forces_of(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p,
                               const Law& law, contact_statistics<Real>& stats, std::size_t count,
                               Index&& index, Touched&& touched) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  struct touch {
    vector force;
    Real ratio;
  };
  for (std::size_t wall = 0; wall < walls.size(); ++wall) {
    auto& w = walls[wall];
    vector total = vector::Zero();
    // the particles on threads, the touching ones added in particle order (ordered_sparse_results)
    ordered_sparse_results<touch>(
        count,
        [&](std::size_t k, touch& out) {
          const std::size_t i = index(k);
          const Real overlap = p.radius[i] - w.distance(p.position[i]);
          if (!(overlap > Real(0))) return false;
          const contact_geometry<Real> g{overlap, -(p.velocity[i] - w.velocity).dot(w.normal), p.radius[i],
                                         p.mass[i]};
          out = {law.normal_force(g) * w.normal, overlap / p.radius[i]};
          return true;
        },
        [&](std::size_t k, const touch& t) {
          const std::size_t i = index(k);
          p.force[i] += t.force;
          total -= t.force;
          touched(wall, i, t.force);
          ++stats.contacts;
          if (t.ratio > stats.max_overlap_ratio) stats.max_overlap_ratio = t.ratio, stats.worst_particle = i;
        });
    w.force = total;
  }
}

/// Adds the wall contact forces of every particle to particles.force with law `law`; resets and
/// accumulates wall.force, updating `stats`.
template <ContactLaw Law, int Dim, class Real>
void accumulate_wall_forces(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p, const Law& law,
                            contact_statistics<Real>& stats) {
  accumulate_wall_forces_of(
      walls, p, law, stats, p.size(), [](std::size_t k) { return k; }, no_wall_record{});
}

/// The same for the particles listed in `subset` only.
template <ContactLaw Law, int Dim, class Real>
void accumulate_wall_forces(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p, const Law& law,
                            contact_statistics<Real>& stats, std::span<const std::uint32_t> subset) {
  accumulate_wall_forces_of(
      walls, p, law, stats, subset.size(), [subset](std::size_t k) { return subset[k]; }, no_wall_record{});
}

/// The same, with touched(wall, particle, force on it) called for every contact in subset order
/// (the distributed DEM sums the walls' forces from these in the serial order).
template <ContactLaw Law, int Dim, class Real, class Touched>
void accumulate_wall_forces(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p, const Law& law,
                            contact_statistics<Real>& stats, std::span<const std::uint32_t> subset,
                            Touched&& touched) {
  accumulate_wall_forces_of(
      walls, p, law, stats, subset.size(), [subset](std::size_t k) { return subset[k]; }, touched);
}

/// Elastic energy stored in the wall contacts of the particles index(0..count-1).
template <ContactLaw Law, int Dim, class Real, class Index>
[[nodiscard]] Real wall_contact_energy_of(std::span<const flat_wall<Dim, Real>> walls,
                                          const particle_set<Dim, Real>& p, const Law& law, std::size_t count,
                                          Index&& index) {
  Real e = 0;
  for (const auto& w : walls) {
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = index(k);
      const Real overlap = p.radius[i] - w.distance(p.position[i]);
      if (overlap > Real(0)) e += law.elastic_energy({overlap, Real(0), p.radius[i], p.mass[i]});
    }
  }
  return e;
}

/// Elastic energy stored in the wall contacts.
template <ContactLaw Law, int Dim, class Real>
[[nodiscard]] Real wall_contact_energy(std::span<const flat_wall<Dim, Real>> walls,
                                       const particle_set<Dim, Real>& p, const Law& law) {
  return wall_contact_energy_of(walls, p, law, p.size(), [](std::size_t k) { return k; });
}

/// The same for the particles listed in `subset` only.
template <ContactLaw Law, int Dim, class Real>
[[nodiscard]] Real wall_contact_energy(std::span<const flat_wall<Dim, Real>> walls,
                                       const particle_set<Dim, Real>& p, const Law& law,
                                       std::span<const std::uint32_t> subset) {
  return wall_contact_energy_of(walls, p, law, subset.size(), [subset](std::size_t k) { return subset[k]; });
}

/// Moves every wall by its velocity over dt.
template <int Dim, class Real>
void advance_walls(std::span<flat_wall<Dim, Real>> walls, Real dt) noexcept {
  for (auto& w : walls) w.point += dt * w.velocity;
}

}  // namespace mrfluid
