// A magnetic model together with the neighbour list its pairs come from: the magnetic component
// a driver (coupled_stepper, or a hand-written loop) holds.
//
//   magnetic_interaction<mutual_dipole<2>> magnetism(model, box, particles, skin);
//   ...contacts at the new positions...
//   magnetism.update(particles, box);      // list update, moments, then forces ADDED to particles.force
//
// The Verlet list covers the model's cutoff r_c plus a skin (coupled_stepper: R_max / 4), and is
// rebuilt only when a particle has moved half the skin. What the last moment update reported and the solver
// iterations summed over the run are kept for observers and checkpoints.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "mrfluid/concepts/magnetic_model.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/verlet_list.hpp"

namespace mrfluid {

template <MagneticModel Model>
class magnetic_interaction {
 public:
  static constexpr int dimension = Model::dimension;
  using real = typename Model::real;
  using model_type = Model;
  using particles_type = particle_set<dimension, real>;
  using box_type = periodic_box<dimension, real>;

  /// The list spans model.cutoff(particles) + skin [m] (skin 0: a fresh search at every update;
  /// default_skin(max_radius) is what coupled_stepper uses).
  /// Refused (invalid_parameter, in the terms set: the magnetic cutoff, the skin, the box length)
  /// when the cutoff is below the contact distance 2 R_max or cutoff + skin exceeds half a
  /// periodic box length (the minimum image).
  magnetic_interaction(Model model, const box_type& box, const particles_type& particles, real skin)
      : model_(std::move(model)), pairs_(checked_list(model_, box, particles, skin)) {}

  /// The default skin, a quarter of the largest particle radius.
  [[nodiscard]] static constexpr real default_skin(real max_radius) noexcept {
    return real(0.25) * max_radius;
  }

  /// Moments at the current positions, then the magnetic forces added to particles.force.
  void update(particles_type& p, const box_type& box) {
    update_pairs(p);
    update_forces(p, box);
  }
  /// update() in two halves, for a driver that lets another list follow this one between them
  /// (coupled_stepper: the contact list, dem_system::evaluate_contacts_from): the neighbour list
  /// (returns whether it was rebuilt), then the moments and forces over it.
  bool update_pairs(const particles_type& p) { return pairs_.update(p.position); }
  void update_forces(particles_type& p, const box_type& box) {
    report_ = model_.update_moments(p, box, pairs_.pairs());
    iterations_ += report_.iterations;
    model_.accumulate_forces(p, box, pairs_.pairs());
  }

  [[nodiscard]] const Model& model() const noexcept { return model_; }
  [[nodiscard]] const verlet_list<dimension, real>& pairs() const noexcept { return pairs_; }
  /// What the last moment update reported (iterations, residual, fall-back).
  [[nodiscard]] const magnetic_report& last_report() const noexcept { return report_; }
  /// Solver iterations summed over every moment update so far.
  [[nodiscard]] long long iterations() const noexcept { return iterations_; }
  /// The pair interaction energy of the current moments (MagneticModel::energy) [J].
  [[nodiscard]] real energy(const particles_type& p, const box_type& box) const {
    return model_.energy(p, box, pairs_.pairs());
  }

  /// Checkpoint hooks: the neighbour list, the solver statistics and the model's own state (if it has any).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    pairs_.save(w, prefix + "pairs.");
    w.add_scalar(prefix + "iterations", static_cast<std::int64_t>(iterations_));
    w.add_scalar(prefix + "last_iterations", static_cast<std::int64_t>(report_.iterations));
    w.add_scalar(prefix + "last_residual", report_.residual);
    if constexpr (requires { model_.save(w, prefix + "model."); }) model_.save(w, prefix + "model.");
  }
  /// Restores what save() wrote; everything is read and checked before anything changes (the
  /// neighbour list's pairs against its reference positions, verlet_list::load), so a refused
  /// load leaves the interaction as it was.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    const auto iterations = r.template scalar<std::int64_t>(prefix + "iterations");
    const auto last = r.template scalar<std::int64_t>(prefix + "last_iterations");
    const double residual = r.template scalar<double>(prefix + "last_residual");
    require(iterations >= 0, prefix + "iterations", iterations, "must be non-negative");
    require(last >= 0 && last <= std::numeric_limits<int>::max(), prefix + "last_iterations", last,
            "must be a non-negative int");
    if constexpr (requires { model_.load(r, prefix + "model."); }) {
      Model model = model_;  // the model's own state (mutual_dipole's predictor) into a copy first
      model.load(r, prefix + "model.");
      pairs_.load(r, prefix + "pairs.");
      model_ = std::move(model);
    } else {
      pairs_.load(r, prefix + "pairs.");  // the last step: it changes nothing unless it succeeds
    }
    iterations_ = iterations;
    report_.iterations = static_cast<int>(last);
    report_.residual = residual;
  }

 private:
  static verlet_list<dimension, real> checked_list(const Model& model, const box_type& box,
                                                   const particles_type& particles, real skin) {
    const real rc = model.cutoff(particles);
    real rmax = 0;
    for (real r : particles.radius) rmax = std::max(rmax, r);
    require(rc >= real(2) * rmax && std::isfinite(rc), "magnetic cutoff r_c", rc,
            "must be finite and at least the contact distance 2 R_max = " + detail::to_text(real(2) * rmax) +
                " (set by cutoff_radii or cutoff; below it the model does nothing)");
    require(skin >= real(0) && std::isfinite(skin), "magnetic skin", skin, "must be non-negative and finite");
    for (int a = 0; a < dimension; ++a) {
      if (!box.periodic(a)) continue;
      const real half = real(0.5) * box.length()[a];
      if (!(rc + skin <= half))
        throw_invalid("magnetic cutoff r_c + skin", rc + skin,
                      "the magnetic cutoff r_c = " + detail::to_text(rc) + " plus the skin " +
                          detail::to_text(skin) +
                          " must be at most half the periodic box length along axis " + std::to_string(a) +
                          " (L = " + detail::to_text(box.length()[a]) +
                          "): use a larger box, a smaller cutoff_radii/cutoff or a smaller skin");
    }
    return verlet_list<dimension, real>(box, rc, skin);
  }

  Model model_;
  verlet_list<dimension, real> pairs_;
  magnetic_report report_{};
  long long iterations_ = 0;
};

}  // namespace mrfluid
