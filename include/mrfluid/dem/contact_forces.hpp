// Normal contact forces between particle pairs: the pair evaluator handed to pair_loop, written
// once for every ContactLaw.
//
// For a pair (i, j) with d = x_j - x_i (minimum image), r = |d|, n = d / r:
//     δ = R_i + R_j - r,  δ' = (v_i - v_j)·n,  R* = R_i R_j / (R_i + R_j),  m* = m_i m_j / (m_i + m_j),
// the law gives F(δ, δ', R*, m*) and the force on i is -F n (on j, +F n; Newton's third law is
// exact because pair_loop applies -F n and +F n from the same number).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/dem/walls.hpp"

namespace mrfluid {

/// Accumulates the pair contact forces of `pairs` (any list containing every touching pair,
/// e.g. a Verlet list with range >= 2 R_max) into particles.force. With threads the forces are
/// evaluated per pair on threads and added, with the statistics, in pair order on the calling
/// thread (ordered_pair_results): the same bits for any thread count.
template <ContactLaw Law, int Dim, class Real>
void accumulate_contact_forces(std::span<const index_pair> pairs, particle_set<Dim, Real>& p,
                               const periodic_box<Dim, Real>& box, const Law& law, Real max_radius,
                               contact_statistics<Real>& stats) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  const Real* MRFLUID_RESTRICT radius = p.radius.data();
  const Real* MRFLUID_RESTRICT mass = p.mass.data();
  const vector* MRFLUID_RESTRICT vel = p.velocity.data();
  std::size_t contacts = 0;
  Real worst = stats.max_overlap_ratio;
  std::size_t worst_i = stats.worst_particle;
  // The force on i; `ratio` the overlap over the smaller radius (left as it is when not touching).
  const auto contact = [&](std::uint32_t i, std::uint32_t j, const vector& d, Real r, Real& ratio)
                           MRFLUID_LAMBDA_INLINE -> vector {
    const Real ri = radius[i], rj = radius[j];
    const Real overlap = ri + rj - r;
    if (!(overlap > Real(0))) return vector::Zero();
    const Real inv_r = Real(1) / r;
    const vector n = d * inv_r;
    const Real mi = mass[i], mj = mass[j];
    const contact_geometry<Real> g{overlap, (vel[i] - vel[j]).dot(n), ri * rj / (ri + rj),
                                   mi * mj / (mi + mj)};
    ratio = overlap / (ri < rj ? ri : rj);
    return -law.normal_force(g) * n;
  };
  const auto note = [&](std::uint32_t i, Real ratio) MRFLUID_LAMBDA_INLINE {
    ++contacts;
    if (ratio > worst) worst = ratio, worst_i = i;
  };
  if (chunk_count(pairs.size(), pairs_per_chunk) <= 1) {
    // one thread: pair_loop's serial loop (it runs serially for this count too), which compiles
    // tighter here than the ordered driver's serial form (3D packings: 5-8 % on one thread)
    pair_loop(
        pairs, p, box,
        [&](std::uint32_t i, std::uint32_t j, const vector& d, Real r) MRFLUID_LAMBDA_INLINE -> vector {
          Real ratio(0);
          const vector f = contact(i, j, d, r, ratio);
          if (ratio > Real(0)) note(i, ratio);
          return f;
        },
        Real(2) * max_radius);
    stats.contacts += contacts;
    stats.max_overlap_ratio = worst;
    stats.worst_particle = worst_i;
    return;
  }
  struct touch {
    vector force;
    Real ratio;
  };
  const Real range2 = Real(4) * max_radius * max_radius;  // (2 R_max)^2
  const detail::image_folder<Dim, Real> fold(box);
  ordered_pair_results<touch>(
      pairs.size(),
      [&](std::size_t k, touch& out) MRFLUID_LAMBDA_INLINE {
        const index_pair& pr = pairs[k];
        const vector d = fold.minimum_image(p.position[pr.i], p.position[pr.j]);
        const Real r2 = d.squaredNorm();
        if (!(r2 < range2) || r2 == Real(0)) return false;
        out.ratio = Real(0);
        out.force = contact(pr.i, pr.j, d, std::sqrt(r2), out.ratio);
        return true;
      },
      [&](std::size_t k, const touch& t) MRFLUID_LAMBDA_INLINE {
        const index_pair& pr = pairs[k];
        p.force[pr.i] += t.force;
        p.force[pr.j] -= t.force;
        if (t.ratio > Real(0)) note(pr.i, t.ratio);
      });
  stats.contacts += contacts;
  stats.max_overlap_ratio = worst;
  stats.worst_particle = worst_i;
}

/// Elastic energy stored in the pair contacts.
template <ContactLaw Law, int Dim, class Real>
[[nodiscard]] Real contact_energy(std::span<const index_pair> pairs, const particle_set<Dim, Real>& p,
                                  const periodic_box<Dim, Real>& box, const Law& law) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  Real e = 0;
  pair_loop(pairs, p, box, [&](std::uint32_t i, std::uint32_t j, const vector&, Real r) {
    const Real ri = p.radius[i], rj = p.radius[j];
    const Real overlap = ri + rj - r;
    if (overlap > Real(0)) e += law.elastic_energy({overlap, Real(0), ri * rj / (ri + rj), Real(1)});
  });
  return e;
}

}  // namespace mrfluid
