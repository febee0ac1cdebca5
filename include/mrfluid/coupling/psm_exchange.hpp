// The particle-fluid exchange of the resolved coupling (PSM, seed Sections 3.2 and 4): the one
// component that converts between the particles (SI) and the lattice (lattice units).
//
// It owns
//  - the solid-coverage map the PSM collision reads (coupling/solid_fraction.hpp),
//  - the SI -> lattice conversion of the particle state that builds the map (positions from the
//    lattice origin x / h, radii r / h, velocities v dt / h, angular velocities w dt),
//  - the hydrodynamic loads of the last fluid step (lattice units, per unit depth in 2D) and their
//    lattice -> SI conversion onto the particles (coupling/hydrodynamic_force.hpp, seed Eq. 3.13).
// A fluid step of the coupled scheme is then
//     exchange.map_particles(particles);    // coverage at the particles' current state
//     fluid.step(...exchange.coverage()...); // PSM collide + stream
//     exchange.collect_loads();             // momentum exchange summed per particle
// and every DEM sub-step of that fluid step calls exchange.add_loads(particles) (held loads).
//
// The construction checks that the fluid, the unit converter and the particle box describe the
// same scene: the fluid's tau equals the converter's, the fluid's lattice viscosity (asked of its
// collision) equals the converter's nu dt / h^2, and the lattice extent times h equals the box
// along every axis, periodic along the same axes. A mismatch is refused with invalid_parameter
// naming the quantity and both values.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/core/units.hpp"
#include "mrfluid/coupling/coupling_units.hpp"
#include "mrfluid/coupling/hydrodynamic_force.hpp"
#include "mrfluid/coupling/solid_fraction.hpp"

namespace mrfluid {

/// A block of a lattice (one MPI rank's part, mpi/distributed_coupled_stepper.hpp): its nodes along
/// each axis and its first global node. A psm_exchange of a block builds the coverage map of the
/// block's nodes only, from the particles it is given (those that can reach the block).
template <int Dim>
struct lattice_block {
  std::array<std::size_t, Dim> extent{}, offset{};
};

template <int Dim, class Real = double>
class psm_exchange {
 public:
  static_assert(Dim == 2 || Dim == 3, "psm_exchange: dimension must be 2 or 3");
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using particles_type = particle_set<Dim, Real>;
  using angular = typename particles_type::angular_vector;
  using coverage_type = solid_coverage<Dim, Real>;
  using loads_type = hydrodynamic_loads<Dim, Real>;

  /// Relative tolerance of the consistency checks (tau, viscosity, box length).
  static constexpr double consistency_tolerance = 1e-9;
  /// Particles below which a thread is not worth its start in the per-particle loops.
  static constexpr std::size_t per_particle_chunk = 2048;

  /// `fluid` is any lattice_fluid (its extent, boundaries, tau and viscosity are checked against
  /// `units` and `box`); `particles` the number of particles the loads are kept for.
  template <class Fluid>
  psm_exchange(const Fluid& fluid, const unit_converter& units, const periodic_box<Dim, Real>& box,
               std::size_t particles)
      : psm_exchange(fluid, units, box, particles, whole_lattice(fluid)) {}

  /// The same for one block of the fluid's lattice: the map covers the block's nodes (local index
  /// x + nx (y + ny z)), wrapping only along the periodic axes the block spans whole; positions are
  /// taken as the image nearest the block along the others.
  template <class Fluid>
  psm_exchange(const Fluid& fluid, const unit_converter& units, const periodic_box<Dim, Real>& box,
               std::size_t particles, const lattice_block<Dim>& block)
      : units_(units),
        h_(static_cast<Real>(units.lattice_spacing())),
        dt_(static_cast<Real>(units.time_step())),
        lower_(box.lower()) {
    static_assert(Fluid::d == Dim, "psm_exchange: the fluid's dimension differs from the particles'");
    agree("fluid tau", static_cast<double>(fluid.tau()), "the unit converter's relaxation time", units.tau());
    agree("fluid lattice viscosity", static_cast<double>(fluid.viscosity()),
          "the unit converter's nu dt / h^2", units.lattice_viscosity());
    lattice_extent<Dim> lat;
    const auto& ext = fluid.extent();
    for (std::size_t a = 0; a < static_cast<std::size_t>(Dim); ++a) {
      lat.n[a] = static_cast<int>(ext[a]);
      lat.periodic[a] = !fluid.parameters().boundary[a].walls;
      const double length = units.lattice_spacing() * static_cast<double>(ext[a]);
      const double box_length = static_cast<double>(box.length()[static_cast<Eigen::Index>(a)]);
      require(std::abs(length - box_length) <= consistency_tolerance * box_length, "box.length", box_length,
              "must equal the lattice extent times h (" + detail::to_text(length) + " m) along axis " +
                  std::to_string(a));
      require(lat.periodic[a] == box.periodic(static_cast<int>(a)), "box.periodic", a,
              "the particle box and the fluid lattice must be periodic along the same axes");
    }
    lattice_extent<Dim> local = lat;
    for (std::size_t a = 0; a < static_cast<std::size_t>(Dim); ++a) {
      require(block.extent[a] >= 1 && block.offset[a] + block.extent[a] <= ext[a], "lattice_block.extent",
              block.extent[a], "the block must lie inside the lattice along axis " + std::to_string(a));
      local.n[a] = static_cast<int>(block.extent[a]);
      offset_[static_cast<Eigen::Index>(a)] = static_cast<Real>(block.offset[a]);
      nodes_[static_cast<Eigen::Index>(a)] = static_cast<Real>(ext[a]);
      centre_[static_cast<Eigen::Index>(a)] = Real(0.5) * static_cast<Real>(block.extent[a]);
      // a periodic axis the block does not span whole is cut: the map clips it, positions take an image
      nearest_image_[a] = lat.periodic[a] && block.extent[a] != ext[a];
      local.periodic[a] = lat.periodic[a] && !nearest_image_[a];
      whole_ = whole_ && block.extent[a] == ext[a];
    }
    coverage_ = std::make_unique<coverage_type>(local);
    resize(particles);
  }

  /// A particle's largest speed in lattice units (v dt / h): the lattice sound speed 1/sqrt(3). The
  /// solid collision relaxes to an equilibrium at the particle's velocity, a low-Mach expansion
  /// that is meaningless beyond it; long before it, the fluid round a moving particle turns unstable
  /// (docs/charts.md, "A particle moving fast through the lattice").
  static constexpr double max_lattice_speed = 0.57735026918962576;

  /// The particles' state (SI) in lattice units, then the coverage map (no allocation once warm).
  /// A particle at or above max_lattice_speed, or with a non-finite velocity, stops the run with
  /// instability_error naming it and `step`, before the map is built from it.
  void map_particles(const particles_type& p, std::size_t step = 0) {
    to_lattice_units(p);
    check_speeds(step);
    build_map();
  }

  /// map_particles in three parts, for a caller that agrees on the speed check with other ranks:
  /// the state in lattice units (the arrays follow p's size: a rank's set changes at a rebuild)...
  void to_lattice_units(const particles_type& p) {
    if (p.size() != x_.size()) resize(p.size());
    const Real inv_h = Real(1) / h_;
    const Real inv_c = dt_ * inv_h;  // 1 / (h / dt)
    parallel_for(
        p.size(),
        [&](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            x_[i] = (p.position[i] - lower_) * inv_h;
            r_[i] = p.radius[i] * inv_h;
            v_[i] = p.velocity[i] * inv_c;
            w_[i] = p.omega[i] * dt_;
          }
        },
        per_particle_chunk);
    if (!whole_) to_block();
  }
  /// ... the fastest particle (its squared speed in lattice units and its index; 0 and 0 for none;
  /// NaN wins) ...
  [[nodiscard]] std::pair<Real, std::size_t> fastest() const {
    Real worst = 0;
    std::size_t which = 0;
    for (std::size_t i = 0; i < v_.size(); ++i) {
      const Real s2 = v_[i].squaredNorm();
      if (!(s2 <= worst)) {  // NaN too
        worst = s2, which = i;
        if (!std::isfinite(s2)) break;
      }
    }
    return {worst, which};
  }
  /// ... and the map.
  void build_map() { coverage_->build(x_, r_, v_, w_); }

  /// Whether a squared lattice speed passes the check of map_particles.
  [[nodiscard]] static bool speed_allowed(Real speed2) noexcept {
    return speed2 < Real(max_lattice_speed * max_lattice_speed);
  }
  /// The error map_particles throws for particle `which` moving at sqrt(speed2) lattice units.
  [[nodiscard]] instability_error speed_error(Real speed2, std::size_t which, std::size_t step) const {
    const Real s = std::sqrt(speed2);
    return instability_error("mrfluid: psm_exchange: particle " + std::to_string(which) + " moves " +
                                 detail::to_text(s) +
                                 " lattice units per step, at or above the lattice sound speed " +
                                 detail::to_text(max_lattice_speed) + " (velocity " +
                                 detail::to_text(s * h_ / dt_) + " m/s) at step " + std::to_string(step),
                             step);
  }

  /// The PSM forces the last collision left in the coverage map, summed per particle.
  void collect_loads() { sum_hydrodynamic_loads(*coverage_, x_.size(), loads_); }

  /// Adds the loads of the last fluid step, in SI (2D: times each sphere's depth 2R), to the forces
  /// and torques of `p`.
  void add_loads(particles_type& p) const { add_hydrodynamic_loads(loads_, units_, p); }

  /// The coverage map (held by pointer: the PSM collision's view of it survives a move).
  [[nodiscard]] coverage_type& coverage() noexcept { return *coverage_; }
  [[nodiscard]] const coverage_type& coverage() const noexcept { return *coverage_; }
  /// The loads of the last fluid step, lattice units (2D: per unit depth).
  [[nodiscard]] const loads_type& loads() const noexcept { return loads_; }
  [[nodiscard]] const coupling_units<Dim>& units() const noexcept { return units_; }

 private:
  template <class Fluid>
  static lattice_block<Dim> whole_lattice(const Fluid& fluid) {
    lattice_block<Dim> b;
    for (std::size_t a = 0; a < static_cast<std::size_t>(Dim); ++a) b.extent[a] = fluid.extent()[a];
    return b;
  }
  void resize(std::size_t particles) {
    x_.resize(particles), r_.resize(particles), v_.resize(particles), w_.resize(particles);
    loads_.resize(particles);
  }
  // Positions from the lattice origin to the block's first node; along a cut periodic axis the
  // image nearest the block's centre (a shift by a whole number of nodes: exact).
  void to_block() {
    for (auto& x : x_) {
      x -= offset_;
      for (Eigen::Index a = 0; a < Dim; ++a) {
        if (!nearest_image_[static_cast<std::size_t>(a)]) continue;
        const Real t = x[a] - centre_[a];
        if (t > Real(0.5) * nodes_[a]) {
          x[a] -= nodes_[a];
        } else if (t < Real(-0.5) * nodes_[a]) {
          x[a] += nodes_[a];
        }
      }
    }
  }
  void check_speeds(std::size_t step) const {
    const auto [worst, which] = fastest();
    if (!speed_allowed(worst)) throw speed_error(worst, which, step);
  }

  static void agree(const char* name, double value, const char* other, double expected) {
    require(std::abs(value - expected) <= consistency_tolerance * std::abs(expected), name, value,
            std::string("must equal ") + other + " (" + detail::to_text(expected) +
                "): the fluid and the unit converter describe different fluids");
  }

  coupling_units<Dim> units_;
  Real h_, dt_;
  vector lower_;
  vector offset_ = vector::Zero(), nodes_ = vector::Zero(), centre_ = vector::Zero();  // lattice units
  std::array<bool, Dim> nearest_image_{};
  bool whole_ = true;  // the block is the whole lattice
  std::unique_ptr<coverage_type> coverage_;
  std::vector<vector> x_, v_;
  std::vector<Real> r_;
  std::vector<angular> w_;
  loads_type loads_;
};

}  // namespace mrfluid
