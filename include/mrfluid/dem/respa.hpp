// Collision sub-stepping as an integrator policy: r-RESPA multiple time stepping (Tuckerman, Berne
// & Martyna 1992) around an integrator with an opening half kick (velocity Verlet). Frictional
// laws included: their contact torques are held and sub-stepped like the contact forces.
//
//   dem_system<2, hertz<>, respa<velocity_verlet>> sys(particles, box, law, respa<velocity_verlet>(8));
//
// The contact forces of the particles in, or about to come into, contact are integrated with M
// velocity-Verlet sub-steps of dt / M (dem/collision_substepping.hpp has the scheme and why); every
// other force ("slow": magnetic, fluid, external) kicks at the outer step dt. With M = 1 it is
// velocity Verlet.
//
// respa<Inner> is the user's choice (M and the inner integrator); dem_system binds it to its
// dimension and float type (respa<Inner>::bound<Dim, Real>, the MultipleTimeStepIntegrator of
// concepts/integrator.hpp), which holds the split forces and the sub-stepping buffers. One outer
// step as dem_system's phases run it:
//   advance:           v += (dt/2m)(F_s - c v)  (opening_kick, slow forces only); then the contacts are
//                      sub-stepped (advance_contacts), leaving x_{n+1} and F_c(x_{n+1});
//   evaluate_contacts: only clears the forces (the contact forces are held here);
//   (the driver adds the slow forces F_s(x_{n+1}))
//   finish:            post_force closes with the slow forces alone, then the contact forces are
//                      added back so that particles.force holds the total (observers, checkpoints).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/collision_substepping.hpp"
#include "mrfluid/dem/contact_forces.hpp"
#include "mrfluid/dem/walls.hpp"
#include "mrfluid/integrate/velocity_verlet.hpp"

namespace mrfluid {

template <int Dim, class Real, class Inner>
class respa_integrator;

/// The r-RESPA policy: M contact sub-steps per step around Inner (which must have an opening kick).
template <class Inner = velocity_verlet>
class respa {
  static_assert(
      requires(Inner & in, particle_set<2, double>& p, double h) { in.opening_kick(p, h); },
      "mrfluid::respa: the inner integrator needs an opening half kick, opening_kick(particles, "
      "dt) (velocity_verlet has one; central_difference keeps velocities at mid-steps and has "
      "none)");

 public:
  using inner_type = Inner;
  template <int Dim, class Real>
  using bound = respa_integrator<Dim, Real, Inner>;

  explicit respa(std::size_t substeps = 1, Inner inner = {})
      : substeps_(checked(substeps)), inner_(std::move(inner)) {}

  [[nodiscard]] std::size_t substeps() const noexcept { return substeps_; }
  [[nodiscard]] const Inner& inner() const noexcept { return inner_; }

 private:
  static std::size_t checked(std::size_t m) {
    require(m >= 1, "collision_substeps", m, "must be at least 1 (1: no sub-stepping)");
    return m;
  }
  std::size_t substeps_;
  Inner inner_;
};

/// respa<Inner> bound to a dimension and float type: the state dem_system drives.
template <int Dim, class Real, class Inner>
class respa_integrator {
 public:
  using particles_type = particle_set<Dim, Real>;
  using wall_type = flat_wall<Dim, Real>;

  explicit respa_integrator(const respa<Inner>& policy)
      : inner_(policy.inner()), substepping_(policy.substeps()) {}

  /// Contact sub-steps per step (the critical-step check applies to dt / substeps()).
  [[nodiscard]] std::size_t substeps() const noexcept { return substepping_.substeps(); }
  /// Particles sub-stepped in the last step, and how often a step was redone (verification).
  [[nodiscard]] std::size_t active_particles() const noexcept { return substepping_.active_particles(); }
  [[nodiscard]] std::size_t redone_steps() const noexcept { return substepping_.redone_steps(); }

  // ---- the MultipleTimeStepIntegrator hooks (called by dem_system) ---------------------------------
  /// The opening half kick with the slow forces of the last step alone; returns the largest speed
  /// after it (for the neighbour-list lookahead of the step).
  Real pre_force(particles_type& p, Real dt) {
    p.force = substepping_.slow_force;
    if (substepping_.holds_torques()) p.torque = substepping_.slow_torque;
    inner_.opening_kick(p, dt);
    return substepping_.prepare(p, dt);
  }
  /// The contact sub-steps: x_n -> x_{n+1} with F_c(x_{n+1}) in particles.force (walls moved, wrapped).
  template <ContactLaw Law>
  void advance_contacts(particles_type& p, std::span<const index_pair> pairs,
                        const periodic_box<Dim, Real>& box, std::span<wall_type> walls, const Law& pair_law,
                        const Law& wall_law, Real max_radius, Real dt, contact_statistics<Real>& stats) {
    substepping_.advance(p, pairs, box, walls, pair_law, wall_law, max_radius, dt, stats);
  }
  /// Keeps the contact forces now in particles.force apart (the initial evaluation); with a
  /// frictional law (`torques`) the contact torques too.
  void hold_contacts(const particles_type& p, bool torques = false) {
    substepping_.contact_force = p.force;
    substepping_.hold_torques(torques);
    if (torques) substepping_.contact_torque = p.torque;
  }
  /// The closing kick with the slow forces now in particles.force, then particles.force += F_c.
  void post_force(particles_type& p, Real dt) {
    keep_slow(p);
    inner_.post_force(p, dt);
    add_held_contacts(p);
  }
  /// particles.force (the slow forces) += the held contact forces, and the slow part kept.
  void complete_initial_forces(particles_type& p) {
    keep_slow(p);
    add_held_contacts(p);
  }
  void reset() noexcept {
    inner_.reset();
    substepping_.clear_springs();
  }
  /// The frictional contacts' springs (a frictional law's contacts live in the sub-steps).
  [[nodiscard]] const contact_history<Dim, Real>& contact_springs() const noexcept {
    return substepping_.contact_springs();
  }

  /// Checkpoint hooks (the split forces are part of the state between steps).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    substepping_.save(w, prefix + "substepping.");
  }
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    substepping_.load(r, prefix + "substepping.");
  }
  /// Particles the restored state is for (0 before the first step); dem_system checks it.
  [[nodiscard]] std::size_t state_size() const noexcept { return substepping_.state_size(); }

 private:
  void keep_slow(const particles_type& p) {
    substepping_.slow_force = p.force;
    if (substepping_.holds_torques()) substepping_.slow_torque = p.torque;
  }
  void add_held_contacts(particles_type& p) const {
    for (std::size_t i = 0; i < p.size(); ++i) p.force[i] += substepping_.contact_force[i];
    if (substepping_.holds_torques()) {
      for (std::size_t i = 0; i < p.size(); ++i) p.torque[i] += substepping_.contact_torque[i];
    }
  }

  Inner inner_;
  collision_substepping<Dim, Real> substepping_;
};

}  // namespace mrfluid
