// Collision sub-stepping: multiple time stepping (r-RESPA; Tuckerman, Berne & Martyna 1992) in
// which the contact forces of the particles that are in, or about to come into, contact are
// integrated with M velocity-Verlet sub-steps of dt/M, while every other force (magnetic, fluid,
// external: "slow") kicks at the outer step dt and particles far from any contact drift once.
//
// Why: a Hertz force F ~ δ^{3/2} is not smooth where a contact opens, so a symplectic scheme
// leaves an energy error in every collision (about 2e-4 at 0.1 of the critical step, falling
// erratically, roughly like dt^2.5..3; docs/dem.md). Refining only the steps near the onset does
// not help (measured): at 0.1 dt_cr a collision lasts ~20 steps and the non-smooth layer spans
// most of it. Refining the whole collision for the colliding particles does, at a cost that scales
// with the particles in contact rather than with all of them.
//
// One outer step of size h, given the split forces at x_n (contact F_c in contact_force, slow
// F_s in slow_force) and after the driver's opening slow kick v += (h/2m)(F_s - c v):
//   1. select: a pair (i, j) of the neighbour list is *close* when its gap
//      |x_j - x_i| - R_i - R_j <= 2 (|v_i| + |v_j|) h, a particle-wall pair when
//      distance - R <= 2 |v - v_wall| h. A particle in a close pair is active; the sub-stepped
//      pairs are every listed pair with two active ends.
//   2. M sub-steps of dt/M for the active particles only: kick (F_c), drift, walls move, F_c at
//      the new positions (active pairs, active particles against walls), kick.
//   3. verify: every pair with exactly one active end must still have a positive gap at the end
//      (the inactive end drifted freely). If not, that particle joins the active set and the
//      sub-steps are redone from the saved state (rare: a particle knocked into a resting one
//      inside one step, e.g. Newton's cradle).
//   4. inactive particles drift h (their contact force is zero throughout: exact); wrap.
// The driver then evaluates F_s at x_{n+1} and closes with v = (v + (h/2m) F_s)/(1 + c h/2m).
// With M = 1 the scheme equals velocity Verlet.
//
// Normal-only contacts exert no torque: rotation is then entirely in the slow kicks. With a
// frictional law (dem/contact/frictional.hpp) the contact torques are held apart like the contact
// forces and kick the spins in the sub-steps too; the contacts' springs live in this object's
// contact_history (the sub-stepped pairs change from step to step; within a step the list is the
// same, so the springs are found by the history's cursor), advance by the sub-step dt / M, and are
// restored with the particles when a step is redone.
// Requirements (checked by dem_system): velocity Verlet, a Verlet skin > 0 (the close pairs come
// from the neighbour list, which is kept complete for the step's motion by a lookahead of
// 2 v_max h). No allocation once the buffers have reached their capacities.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/contact_forces.hpp"
#include "mrfluid/dem/contact_history.hpp"
#include "mrfluid/dem/frictional_contact_forces.hpp"
#include "mrfluid/dem/walls.hpp"

namespace mrfluid {

template <int Dim, class Real>
class collision_substepping {
 public:
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using particles_type = particle_set<Dim, Real>;
  using angular_vector = typename particles_type::angular_vector;
  using wall_type = flat_wall<Dim, Real>;

  /// Margin factor of the selection: a pair is close when its gap is at most this many times
  /// the distance it can close at its current speeds in one step.
  static constexpr Real closing_margin = Real(2);

  explicit collision_substepping(std::size_t substeps = 1) : substeps_(checked(substeps)) {}

  [[nodiscard]] std::size_t substeps() const noexcept { return substeps_; }
  [[nodiscard]] bool enabled() const noexcept { return substeps_ > 1; }

  /// Contact and slow forces at the current state (what step() expects on entry).
  std::vector<vector> contact_force;
  std::vector<vector> slow_force;
  /// The same for the torques, held only with a frictional law (holds_torques()).
  std::vector<angular_vector> contact_torque;
  std::vector<angular_vector> slow_torque;

  /// Whether the contact torques are held apart (a frictional law's contacts exert torques).
  [[nodiscard]] bool holds_torques() const noexcept { return torques_; }
  void hold_torques(bool on) noexcept { torques_ = on; }
  /// The frictional contacts' springs (frictional laws only) and the slip work so far.
  [[nodiscard]] const contact_history<Dim, Real>& contact_springs() const noexcept { return history_; }
  /// Forgets the springs (dem_system::reset).
  void clear_springs() noexcept { history_.clear(); }

  /// Particles sub-stepped in the last step, and how often a step was redone (verification).
  [[nodiscard]] std::size_t active_particles() const noexcept { return active_.size(); }
  [[nodiscard]] std::size_t redone_steps() const noexcept { return redone_; }

  /// Before advance (after the opening kick): the selection reach 2 h |v_i| of every particle;
  /// returns the largest speed (for the neighbour-list lookahead).
  Real prepare(const particles_type& p, Real h) {
    reach_.resize(p.size());
    prepared_ = true;
    Real v2_max = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Real v2 = p.velocity[i].squaredNorm();
      v2_max = v2 > v2_max ? v2 : v2_max;
      reach_[i] = closing_margin * h * std::sqrt(v2);
    }
    return std::sqrt(v2_max);
  }

  /// Steps 1-4 of the header comment (after prepare). `pairs` must contain every pair that can touch within
  /// the step; on return p.force holds the contact forces F_c(x_{n+1}) (also in contact_force), the walls
  /// have moved by h and `stats` describes the contacts at x_{n+1}.
  template <ContactLaw Law>
  void advance(particles_type& p, std::span<const index_pair> pairs, const periodic_box<Dim, Real>& box,
               std::span<wall_type> walls, const Law& pair_law, const Law& wall_law, Real max_radius, Real h,
               contact_statistics<Real>& stats) {
    const std::size_t n = p.size();
    const detail::image_folder<Dim, Real> fold(box);
    if (!prepared_) prepare(p, h);  // the reach must be of this step's velocities
    prepared_ = false;
    constexpr bool frictional = FrictionalContactLawIn<Law, Dim>;
    select(p, pairs, fold, walls, h);
    save_state<frictional>(p, walls);
    for (;;) {
      ++pass_;  // a new sub-stepped pair list: the springs are searched by key once
      substep_active(p, box, walls, pair_law, wall_law, max_radius, h, stats);
      if (verify(p, fold, h)) break;
      ++redone_;
      restore_state<frictional>(p, walls);
      collect_pairs(pairs);
      save_state<frictional>(p, walls);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (active_flag_[i]) {
        contact_force[i] = p.force[i];
        if constexpr (frictional) contact_torque[i] = p.torque[i];
      } else {
        p.position[i] += h * p.velocity[i];
        contact_force[i].setZero();
        p.force[i].setZero();
        if constexpr (frictional)
          contact_torque[i] = particles_type::zero_angular(), p.torque[i] = contact_torque[i];
      }
      p.position[i] = fold.wrap(p.position[i]);
    }
  }

  /// Checkpoint hooks (the split forces are part of the state between steps).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    w.add(prefix + "contact_force", contact_force);
    w.add(prefix + "slow_force", slow_force);
    w.add_scalar(prefix + "redone", static_cast<std::uint64_t>(redone_));
    w.add_scalar(prefix + "torques", std::uint8_t{torques_});
    if (torques_) {
      w.add(prefix + "contact_torque", contact_torque);
      w.add(prefix + "slow_torque", slow_torque);
      history_.save(w, prefix + "contact_history.");
    }
  }
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    std::vector<vector> contact, slow;
    r.read(prefix + "contact_force", contact);
    r.read(prefix + "slow_force", slow);
    const auto redone = r.template scalar<std::uint64_t>(prefix + "redone");
    require(contact.size() == slow.size(), prefix + "slow_force (count)", slow.size(),
            "must equal the count of " + prefix + "contact_force, " + std::to_string(contact.size()));
    for (std::size_t k = 0; k < contact.size(); ++k)
      require(contact[k].allFinite() && slow[k].allFinite(),
              prefix + "contact_force/slow_force [" + std::to_string(k) + "]", contact[k].transpose(),
              "must be finite");
    const bool torques = r.template scalar<std::uint8_t>(prefix + "torques") != 0;
    std::vector<angular_vector> contact_t, slow_t;
    contact_history<Dim, Real> springs;
    if (torques) {
      r.read(prefix + "contact_torque", contact_t);
      r.read(prefix + "slow_torque", slow_t);
      require(contact_t.size() == contact.size() && slow_t.size() == contact.size(),
              prefix + "contact_torque/slow_torque (count)", contact_t.size(),
              "must equal the count of " + prefix + "contact_force, " + std::to_string(contact.size()));
      springs.load(r, prefix + "contact_history.", contact.size());
    }
    contact_force = std::move(contact), slow_force = std::move(slow);
    contact_torque = std::move(contact_t), slow_torque = std::move(slow_t);
    history_ = std::move(springs);
    torques_ = torques;
    redone_ = static_cast<std::size_t>(redone);
  }
  /// Particles the restored split forces are for (0 before the first step).
  [[nodiscard]] std::size_t state_size() const noexcept { return contact_force.size(); }

 private:
  static std::size_t checked(std::size_t m) {
    require(m >= 1, "collision_substeps", m, "must be at least 1 (1: no sub-stepping)");
    return m;
  }

  void select(const particles_type& p, std::span<const index_pair> pairs,
              const detail::image_folder<Dim, Real>& fold, std::span<wall_type> walls, Real h) {
    const std::size_t n = p.size();
    active_flag_.assign(n, 0);
    for (const index_pair& pr : pairs) {
      // gap <= reach, compared squared: r <= R_i + R_j + reach_i + reach_j
      const Real r2 = fold.minimum_image(p.position[pr.i], p.position[pr.j]).squaredNorm();
      const Real limit = p.radius[pr.i] + p.radius[pr.j] + reach_[pr.i] + reach_[pr.j];
      if (r2 <= limit * limit) active_flag_[pr.i] = 1, active_flag_[pr.j] = 1;
    }
    for (const auto& w : walls) {
      for (std::size_t i = 0; i < n; ++i) {
        const Real gap = w.distance(p.position[i]) - p.radius[i];
        if (gap <= closing_margin * h * (p.velocity[i] - w.velocity).norm()) active_flag_[i] = 1;
      }
    }
    collect_pairs(pairs);
  }

  // active_ from the flags; inner_ = pairs with two active ends, boundary_ = with one
  void collect_pairs(std::span<const index_pair> pairs) {
    active_.clear();
    for (std::size_t i = 0; i < active_flag_.size(); ++i)
      if (active_flag_[i]) active_.push_back(static_cast<std::uint32_t>(i));
    inner_.clear();
    boundary_.clear();
    for (const index_pair& pr : pairs) {
      const int ends = active_flag_[pr.i] + active_flag_[pr.j];
      if (ends == 2) inner_.push_back(pr);
      if (ends == 1) boundary_.push_back(pr);
    }
  }

  template <bool Frictional>
  void save_state(const particles_type& p, std::span<const wall_type> walls) {
    saved_active_.assign(active_.begin(), active_.end());
    saved_x_.clear(), saved_v_.clear(), saved_walls_.clear();
    for (const std::uint32_t i : active_)
      saved_x_.push_back(p.position[i]), saved_v_.push_back(p.velocity[i]);
    for (const auto& w : walls) saved_walls_.push_back(w.point);
    if constexpr (Frictional) {
      saved_omega_.clear();
      for (const std::uint32_t i : active_) saved_omega_.push_back(p.omega[i]);
      saved_history_ = history_;  // copy-assignment reuses the capacity: no allocation once warm
    }
  }

  // back to the state of save_state; particles activated since were not moved yet
  template <bool Frictional>
  void restore_state(particles_type& p, std::span<wall_type> walls) {
    for (std::size_t k = 0; k < saved_active_.size(); ++k) {
      const std::uint32_t i = saved_active_[k];
      p.position[i] = saved_x_[k], p.velocity[i] = saved_v_[k];
      if constexpr (Frictional) p.omega[i] = saved_omega_[k];
    }
    for (std::size_t k = 0; k < walls.size(); ++k) walls[k].point = saved_walls_[k];
    if constexpr (Frictional) history_ = saved_history_;
  }

  template <ContactLaw Law>
  void substep_active(particles_type& p, const periodic_box<Dim, Real>& box, std::span<wall_type> walls,
                      const Law& pair_law, const Law& wall_law, Real max_radius, Real h,
                      contact_statistics<Real>& stats) {
    constexpr bool frictional = FrictionalContactLawIn<Law, Dim>;
    const Real hs = h / static_cast<Real>(substeps_);
    const Real half = Real(0.5) * hs;
    for (const std::uint32_t i : active_) p.force[i] = contact_force[i];
    if constexpr (frictional) {
      for (const std::uint32_t i : active_) p.torque[i] = contact_torque[i];
    }
    if (active_.empty()) {  // nothing in contact: walls still move, the statistics are empty
      for (std::size_t s = 0; s < substeps_; ++s) advance_walls(walls, hs);
      stats = {};
      for (auto& w : walls) w.force.setZero();
      return;
    }
    for (std::size_t s = 0; s < substeps_; ++s) {
      for (const std::uint32_t i : active_) {
        p.velocity[i] += (half / p.mass[i]) * p.force[i];
        p.position[i] += hs * p.velocity[i];
        p.force[i].setZero();
        if constexpr (frictional) {
          p.omega[i] += (half / p.inertia[i]) * p.torque[i];
          p.torque[i] = particles_type::zero_angular();
        }
      }
      advance_walls(walls, hs);
      stats = {};
      if constexpr (frictional) {
        accumulate_frictional_contact_forces(std::span<const index_pair>(inner_), pass_, p, box, pair_law, hs,
                                             history_, stats);
        if (!walls.empty())
          accumulate_frictional_wall_forces(walls, p, wall_law, hs, history_, stats,
                                            std::span<const std::uint32_t>(active_));
      } else {
        accumulate_contact_forces(std::span<const index_pair>(inner_), p, box, pair_law, max_radius, stats);
        if (!walls.empty())
          accumulate_wall_forces(walls, p, wall_law, stats, std::span<const std::uint32_t>(active_));
      }
      for (const std::uint32_t i : active_) {
        p.velocity[i] += (half / p.mass[i]) * p.force[i];
        if constexpr (frictional) p.omega[i] += (half / p.inertia[i]) * p.torque[i];
      }
    }
  }

  // step 3: a pair with one active end must not touch at the end; else activate its other end
  bool verify(const particles_type& p, const detail::image_folder<Dim, Real>& fold, Real h) {
    bool ok = true;
    for (const index_pair& pr : boundary_) {
      const vector xi =
          active_flag_[pr.i] ? p.position[pr.i] : vector(p.position[pr.i] + h * p.velocity[pr.i]);
      const vector xj =
          active_flag_[pr.j] ? p.position[pr.j] : vector(p.position[pr.j] + h * p.velocity[pr.j]);
      if (fold.minimum_image(xi, xj).norm() < p.radius[pr.i] + p.radius[pr.j]) {
        active_flag_[pr.i] = 1, active_flag_[pr.j] = 1;
        ok = false;
      }
    }
    return ok;
  }

  std::size_t substeps_;
  std::size_t redone_ = 0;
  std::size_t pass_ = 0;   // counts the sub-stepped pair lists (the history's list build)
  bool torques_ = false;   // contact torques held apart (a frictional law)
  bool prepared_ = false;  // prepare() ran for the coming advance()
  std::vector<std::uint8_t> active_flag_;
  std::vector<Real> reach_;  // closing_margin h |v_i|, from prepare()
  std::vector<std::uint32_t> active_, saved_active_;
  std::vector<index_pair> inner_, boundary_;
  std::vector<vector> saved_x_, saved_v_, saved_walls_;
  std::vector<angular_vector> saved_omega_;
  contact_history<Dim, Real> history_, saved_history_;
};

}  // namespace mrfluid
