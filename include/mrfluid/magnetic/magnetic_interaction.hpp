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

#include <cstdint>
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
  magnetic_interaction(Model model, const box_type& box, const particles_type& particles, real skin)
      : model_(std::move(model)), pairs_(box, model_.cutoff(particles), skin) {}

  /// The default skin, a quarter of the largest particle radius.
  [[nodiscard]] static constexpr real default_skin(real max_radius) noexcept {
    return real(0.25) * max_radius;
  }

  /// Moments at the current positions, then the magnetic forces added to particles.force.
  void update(particles_type& p, const box_type& box) {
    pairs_.update(p.position);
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

  /// Checkpoint hooks: the neighbour list and the solver statistics.
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    pairs_.save(w, prefix + "pairs.");
    w.add_scalar(prefix + "iterations", static_cast<std::int64_t>(iterations_));
    w.add_scalar(prefix + "last_iterations", static_cast<std::int64_t>(report_.iterations));
    w.add_scalar(prefix + "last_residual", report_.residual);
  }
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    pairs_.load(r, prefix + "pairs.");
    iterations_ = r.template scalar<std::int64_t>(prefix + "iterations");
    report_.iterations = static_cast<int>(r.template scalar<std::int64_t>(prefix + "last_iterations"));
    report_.residual = r.template scalar<double>(prefix + "last_residual");
  }

 private:
  Model model_;
  verlet_list<dimension, real> pairs_;
  magnetic_report report_{};
  long long iterations_ = 0;
};

}  // namespace mrfluid
