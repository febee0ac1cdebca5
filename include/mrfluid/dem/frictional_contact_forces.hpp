// Frictional contact forces and torques, pairs and walls: the kinematics of each touching contact
// built from the particles, handed with the contact's springs (dem/contact_history.hpp) to a
// FrictionalContactLaw (dem/contact/frictional.hpp), and the force and torques it returns
// accumulated. dem_system takes this path for a frictional law at compile time; a normal-only law
// takes dem/contact_forces.hpp and pays nothing for friction.
//
// For a pair (i, j), d = x_j - x_i (minimum image), r = |d|, n = d / r, δ = R_i + R_j - r:
// the contact point lies in the middle of the overlap, at lever arms l_i = R_i - δ/2 and
// l_j = R_j - δ/2 from the centres (l_i + l_j = r: the pair's torques conserve angular momentum),
// and the velocity of i relative to j there is v_c = v_i - v_j + ω_i × (l_i n) + ω_j × (l_j n).
// For a wall (unit normal N into the domain) n = -N, l_i = R_i - δ (the contact point on the
// plane) and v_c = v_i - v_wall + ω_i × (l_i n); the wall does not rotate.
//
// The springs advance by v_t Δt with the step Δt just taken (positions at t + Δt; with central
// differences the velocities are those of the mid-step, the secant of the step). A contact that
// closed during the step has been touching for about δ / δ' of it (δ' the approach rate), and its
// spring starts with v_t min(Δt, δ / δ'): the onset then costs a second-order error in Δt, not
// the first-order one of a whole step's increment (a tangential oscillation's phase error up to
// ω_t Δt otherwise).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/contact/frictional.hpp"
#include "mrfluid/dem/contact_history.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/dem/walls.hpp"

namespace mrfluid {

namespace detail {
template <class Real>
void note_contact(contact_statistics<Real>& stats, Real ratio, std::size_t i) noexcept {
  ++stats.contacts;
  if (ratio > stats.max_overlap_ratio) stats.max_overlap_ratio = ratio, stats.worst_particle = i;
}
/// The part of the step a contact that closed in it has been touching: δ / δ', at most Δt.
template <class Real>
[[nodiscard]] Real onset_step(const contact_geometry<Real>& g, Real dt) noexcept {
  return g.approach_rate * dt > g.overlap ? g.overlap / g.approach_rate : dt;
}
}  // namespace detail

/// Pair contacts of `pairs` (a list built `list_build` times, holding every touching pair): forces
/// and torques into the particles, springs kept in `history`, statistics into `stats`.
template <class Law, int Dim, class Real>
requires FrictionalContactLawIn<Law, Dim>
void accumulate_frictional_contact_forces(std::span<const index_pair> pairs, std::size_t list_build,
                                          particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                                          const Law& law, Real dt, contact_history<Dim, Real>& history,
                                          contact_statistics<Real>& stats) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using record = typename contact_history<Dim, Real>::record;
  const detail::image_folder<Dim, Real> fold(box);
  history.begin_pass(list_build);
  struct touch {
    contact_response<Dim, Real> response;
    Real ratio;
  };
  // Pair k: false when not touching; else its response and its spring recorded into `kept`.
  const auto contact = [&](std::size_t k, std::size_t& cursor, std::vector<record>& kept,
                           touch& out) MRFLUID_LAMBDA_INLINE {
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    const vector d = fold.minimum_image(p.position[i], p.position[j]);
    const Real r2 = d.squaredNorm();
    const Real ri = p.radius[i], rj = p.radius[j];
    const Real reach = ri + rj;
    if (!(r2 < reach * reach) || r2 == Real(0)) return false;
    const Real r = std::sqrt(r2);
    const Real overlap = reach - r;
    const vector n = d / r;
    const Real li = ri - Real(0.5) * overlap, lj = rj - Real(0.5) * overlap;
    const Real mi = p.mass[i], mj = p.mass[j];
    const contact_state<Dim, Real> c{
        {overlap, (p.velocity[i] - p.velocity[j]).dot(n), ri * rj / reach, mi * mj / (mi + mj)},
        n,
        li,
        lj,
        p.velocity[i] - p.velocity[j] + detail::cross<Real, Dim>(p.omega[i], li * n) +
            detail::cross<Real, Dim>(p.omega[j], lj * n),
        p.omega[i] - p.omega[j]};
    const auto slot = static_cast<std::uint32_t>(k);
    const std::uint64_t key = contact_history<Dim, Real>::key(i, j);
    contact_spring<Dim, Real> spring;
    const bool continuing = history.find(cursor, slot, key, spring);
    out.response = law.respond(c, spring, continuing ? dt : detail::onset_step(c.normal_problem, dt));
    out.ratio = overlap / (ri < rj ? ri : rj);
    kept.push_back({key, slot, spring});
    return true;
  };
  Real slip(0);
  const auto add = [&](std::size_t k, const touch& t) MRFLUID_LAMBDA_INLINE {
    const std::uint32_t i = pairs[k].i, j = pairs[k].j;
    p.force[i] += t.response.force;
    p.force[j] -= t.response.force;
    p.torque[i] += t.response.torque_i;
    p.torque[j] += t.response.torque_j;
    slip += t.response.slip_work;
    detail::note_contact(stats, t.ratio, i);
  };
  const std::size_t chunks = chunk_count(pairs.size(), pairs_per_chunk);
  if (chunks <= 1) {
    std::vector<record>& kept = history.records();
    std::size_t cursor = history.cursor_at(0);
    touch t{};
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (contact(k, cursor, kept, t)) add(k, t);
  } else {
    // each chunk of pairs on a thread with its own cursor and records; the forces, the slip work
    // and the statistics added in pair order, the records joined in chunk order: the serial bits
    auto& results = detail::pair_results<touch>();
    if (results.size() < pairs.size()) results.resize(pairs.size());  // grows only
    auto& chunk_records = history.chunk_records();
    chunk_records.prepare(chunks);
    parallel_chunks(pairs.size(), chunks, [&](std::size_t c, std::size_t first, std::size_t last) {
      std::vector<record>& kept = chunk_records.start(c);
      std::size_t cursor = history.cursor_at(static_cast<std::uint32_t>(first));
      for (std::size_t k = first; k < last; ++k)
        results[k].valid = contact(k, cursor, kept, results[k].value);
    });
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (results[k].valid) add(k, results[k].value);
    history.keep_chunks();
  }
  history.end_pass(slip);
}

/// Wall contacts of the particles index(0..count-1) with a frictional law: forces and torques into
/// the particles, wall.force reset and accumulated, springs in `history`.
template <class Law, int Dim, class Real, class Index>
requires FrictionalContactLawIn<Law, Dim>
void accumulate_frictional_wall_forces_of(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p,
                                          const Law& law, Real dt, contact_history<Dim, Real>& history,
                                          contact_statistics<Real>& stats, std::size_t count, Index&& index) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  history.prepare_walls(walls.size(), p.size());
  struct touch {
    contact_response<Dim, Real> response;
    Real ratio;
  };
  Real slip(0);
  for (std::size_t w = 0; w < walls.size(); ++w) {
    auto& wall = walls[w];
    vector total = vector::Zero();
    // the particles on threads (each its own springs), the touching ones added in particle order
    ordered_sparse_results<touch>(
        count,
        [&](std::size_t k, touch& out) {
          const std::size_t i = index(k);
          auto& spring = history.wall_spring(w, i);
          auto& touching = history.wall_touching(w, i);
          const Real overlap = p.radius[i] - wall.distance(p.position[i]);
          if (!(overlap > Real(0))) {
            spring = {}, touching = 0;
            return false;
          }
          const vector n = -wall.normal;
          const Real li = p.radius[i] - overlap;
          const vector dv = p.velocity[i] - wall.velocity;
          const contact_state<Dim, Real> c{
              {overlap, dv.dot(n), p.radius[i], p.mass[i]},      n,         li, Real(0),
              dv + detail::cross<Real, Dim>(p.omega[i], li * n), p.omega[i]};
          out.response =
              law.respond(c, spring, touching != 0 ? dt : detail::onset_step(c.normal_problem, dt));
          out.ratio = overlap / p.radius[i];
          touching = 1;
          return true;
        },
        [&](std::size_t k, const touch& t) {
          const std::size_t i = index(k);
          p.force[i] += t.response.force;
          p.torque[i] += t.response.torque_i;
          total -= t.response.force;
          slip += t.response.slip_work;
          detail::note_contact(stats, t.ratio, i);
        });
    wall.force = total;
  }
  history.add_slip_work(slip);
}

/// Wall contacts of every particle with a frictional law.
template <class Law, int Dim, class Real>
requires FrictionalContactLawIn<Law, Dim>
void accumulate_frictional_wall_forces(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p,
                                       const Law& law, Real dt, contact_history<Dim, Real>& history,
                                       contact_statistics<Real>& stats) {
  accumulate_frictional_wall_forces_of(walls, p, law, dt, history, stats, p.size(),
                                       [](std::size_t k) { return k; });
}

/// The same for the particles listed in `subset` only (collision sub-stepping's active particles).
template <class Law, int Dim, class Real>
requires FrictionalContactLawIn<Law, Dim>
void accumulate_frictional_wall_forces(std::span<flat_wall<Dim, Real>> walls, particle_set<Dim, Real>& p,
                                       const Law& law, Real dt, contact_history<Dim, Real>& history,
                                       contact_statistics<Real>& stats,
                                       std::span<const std::uint32_t> subset) {
  accumulate_frictional_wall_forces_of(walls, p, law, dt, history, stats, subset.size(),
                                       [subset](std::size_t k) { return subset[k]; });
}

/// Energy stored in the springs of the last pass (pairs and walls) [J].
template <class Law, int Dim, class Real>
requires FrictionalContactLawIn<Law, Dim>
[[nodiscard]] Real frictional_spring_energy(const contact_history<Dim, Real>& history,
                                            const particle_set<Dim, Real>& p,
                                            const periodic_box<Dim, Real>& box,
                                            std::span<const flat_wall<Dim, Real>> walls, const Law& pair_law,
                                            const Law& wall_law) {
  Real e(0);
  for (const auto& rec : history.pair_contacts()) {
    const auto i = static_cast<std::size_t>(rec.key >> 32),
               j = static_cast<std::size_t>(rec.key & 0xffffffffu);
    const Real overlap = p.radius[i] + p.radius[j] - box.minimum_image(p.position[i], p.position[j]).norm();
    if (!(overlap > Real(0))) continue;
    const Real reach = p.radius[i] + p.radius[j];
    e += pair_law.spring_energy(contact_geometry<Real>{overlap, Real(0), p.radius[i] * p.radius[j] / reach,
                                                       p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])},
                                rec.value);
  }
  const auto& springs = history.wall_springs();
  if (springs.size() == walls.size() * p.size()) {
    for (std::size_t w = 0; w < walls.size(); ++w) {
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Real overlap = p.radius[i] - walls[w].distance(p.position[i]);
        if (overlap > Real(0)) {
          e += wall_law.spring_energy(contact_geometry<Real>{overlap, Real(0), p.radius[i], p.mass[i]},
                                      springs[w * p.size() + i]);
        }
      }
    }
  }
  return e;
}

}  // namespace mrfluid
