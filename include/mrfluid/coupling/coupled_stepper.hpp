// The coupled LBM-DEM stepper: one class template that takes every policy, checks at compile
// time that they fit together, and advances the whole system one fluid step at a time.
//
//   coupled_stepper<Lattice, Collision, Contact, Magnetic, Integrator, Hydrodynamics, Real, Streaming>
//
// (the choices of each slot: coupling/scene_policies.hpp). One step (seed Section 4) is n_s DEM
// sub-steps of dt / n_s (n_s = 1 without a fluid); each sub-step moves the particles
// (integrator.pre_force), then evaluates the forces at the new positions: contacts (dem_system),
// magnetic moments and forces over the pairs within the magnetic cutoff, and the hydrodynamic
// forces. With resolved_lattice, the force evaluation of the first sub-step also advances the
// fluid: it maps the particles onto the lattice (solid fractions and solid velocities, SI ->
// lattice units), runs one LB step (PSM collide + stream) and sums the momentum exchange into a
// force and torque per particle, which every sub-step of this fluid step then adds (held fixed).
// Free draining adds the Stokes drag, unless the overdamped integrator carries it.
//
// Why the fluid steps inside the force evaluation: with the central-difference (leapfrog)
// integrator each force evaluation enters the velocities exactly once, over the next sub-step, so
// every impulse the fluid gives up reaches the particles exactly once, one sub-step later. Fluid
// plus particle momentum is then conserved to round-off, up to the one held sub-step impulse still
// pending (tests/unit/stepper). The forces at the initial state (evaluated before the first
// sub-step) carry no hydrodynamic part: the fluid has not yet acted.
//
// A slot that names a "no_..." policy compiles to nothing: the member is an empty type, the code
// path an `if constexpr` that is never instantiated. Components are built by the user exactly as
// they would be used alone (a lattice_fluid, a dem_system) and handed over, so the stepper with
// no particles IS the plain fluid solver and the stepper with no fluid IS the DEM core.
//
// The stepper owns the solid-coverage map the PSM collision reads; it is held by pointer so the
// collision's binding survives a move of the stepper.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/concepts/magnetic_model.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/units.hpp"
#include "mrfluid/coupling/coupling_units.hpp"
#include "mrfluid/coupling/hydrodynamic_force.hpp"
#include "mrfluid/coupling/scene_policies.hpp"
#include "mrfluid/coupling/solid_fraction.hpp"
#include "mrfluid/coupling/stokes_drag.hpp"
#include "mrfluid/coupling/subcycling.hpp"
#include "mrfluid/dem/dem_system.hpp"
#include "mrfluid/dem/verlet_list.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/io/checkpoint.hpp"
#include "mrfluid/lbm/fluid.hpp"
#include "mrfluid/observe/observers.hpp"

namespace mrfluid {

namespace detail {
template <class T>
inline constexpr bool is_overdamped_v = false;
template <class D>
inline constexpr bool is_overdamped_v<overdamped<D>> = true;

// Lazy selection: the component type is only named when the scene has the component.
template <bool Has, class L, class C, class R, class S>
struct fluid_slot {
  using type = absent<0>;
};
template <class L, class C, class R, class S>
struct fluid_slot<true, L, C, R, S> {
  using type = lattice_fluid<L, C, R, S>;
};
template <bool Has, int Dim, class Law, class Integ>
struct dem_slot {
  using type = absent<1>;
};
template <int Dim, class Law, class Integ>
struct dem_slot<true, Dim, Law, Integ> {
  using type = dem_system<Dim, Law, Integ>;
};
}  // namespace detail

template <class LatticeT, class Collision, class Contact, class Magnetic, class Integ, class Hydro,
          class Real = double, class Streaming = two_lattice>
class coupled_stepper {
 public:
  static constexpr int dimension = LatticeT::d;
  static constexpr bool has_fluid = !detail::is_no_lattice_v<LatticeT>;
  static constexpr bool has_particles = !std::is_same_v<Contact, no_particles>;
  static constexpr bool has_magnetism = !std::is_same_v<Magnetic, no_magnetism>;
  static constexpr bool resolved = std::is_same_v<Hydro, resolved_lattice>;
  static constexpr bool free_draining = !resolved && !std::is_same_v<Hydro, no_hydrodynamics>;
  static constexpr bool overdamped_motion = detail::is_overdamped_v<Integ>;

  // ---- compile-time compatibility of the policies ------------------------------------------------
  static_assert(std::is_floating_point_v<Real>, "coupled_stepper: Real must be a floating-point type");
  static_assert(has_fluid == !std::is_same_v<Collision, no_collision>,
                "coupled_stepper: a fluid lattice needs a collision (bgk or psm), and no_lattice needs "
                "no_collision");
  static_assert(!detail::is_psm_v<Collision> || has_particles,
                "coupled_stepper: a PSM collision needs particles (use bgk for a plain fluid)");
  static_assert(!detail::is_psm_v<Collision> || resolved,
                "coupled_stepper: a PSM collision goes with the resolved_lattice hydrodynamics");
  static_assert(!resolved || (has_fluid && detail::is_psm_v<Collision>),
                "coupled_stepper: resolved_lattice hydrodynamics needs a fluid lattice with a PSM collision");
  static_assert(has_particles || (!has_magnetism && std::is_same_v<Hydro, no_hydrodynamics> &&
                                  std::is_same_v<Integ, no_integrator>),
                "coupled_stepper: a scene without particles takes no_magnetism, no_integrator and "
                "no_hydrodynamics");
  static_assert(!has_particles || !std::is_same_v<Integ, no_integrator>,
                "coupled_stepper: particles need an integrator");
  static_assert(!(overdamped_motion && resolved),
                "coupled_stepper: the overdamped integrator is for free-draining scenes; a resolved "
                "fluid needs an inertial integrator (central_difference, velocity_verlet)");
  static_assert(!has_magnetism || MagneticModel<Magnetic>,
                "coupled_stepper: the Magnetic policy does not satisfy the MagneticModel concept");

  template <class M, bool Has>
  static constexpr bool magnetic_dimension_matches() {
    if constexpr (Has) {
      return M::dimension == dimension;
    } else {
      return true;
    }
  }
  static_assert(magnetic_dimension_matches<Magnetic, has_magnetism>(),
                "coupled_stepper: the magnetic model's dimension differs from the lattice's (e.g. a D2Q9 "
                "lattice with 3D particles)");
  // (psm has no dimension of its own: its coverage map, solid_coverage<dimension, Real>, is the
  // lattice's, and lbm/psm.hpp checks it against the lattice at compile time.)

  // ---- component types ------------------------------------------------------------------------------
  using fluid_type = typename detail::fluid_slot<has_fluid, LatticeT, Collision, Real, Streaming>::type;
  using dem_type = typename detail::dem_slot<has_particles, dimension, Contact, Integ>::type;
  using magnetic_type = std::conditional_t<has_magnetism, Magnetic, detail::absent<2>>;
  using hydro_type = std::conditional_t<free_draining, Hydro, detail::absent<3>>;
  using particles_type = particle_set<dimension, Real>;
  using vector = Eigen::Matrix<Real, dimension, 1>;

  /// A pure fluid: equals lattice_fluid step for step.
  explicit coupled_stepper(fluid_type fluid) requires(has_fluid && !has_particles)
      : fluid_(std::move(fluid)) {}

  /// Particles without a fluid lattice, advanced by steps of dt [s].
  coupled_stepper(dem_type dem, magnetic_type magnetic, hydro_type hydro,
                  Real dt) requires(!has_fluid && has_particles)
      : dem_(std::move(dem)),
        magnetic_(std::move(magnetic)),
        hydro_(std::move(hydro)),
        dem_dt_(dt),
        step_dt_(dt) {
    require(dt > Real(0) && std::isfinite(dt), "dt", dt, "must be positive and finite");
    init_magnetism();
  }

  /// Particles in a resolved fluid. The fluid step dt comes from `units`; each fluid step runs
  /// n_s DEM sub-steps, the smallest n_s with dt / n_s <= max_dem_dt (coupling/subcycling.hpp).
  coupled_stepper(fluid_type fluid, const unit_converter& units, dem_type dem, magnetic_type magnetic,
                  Real max_dem_dt) requires(has_fluid&& has_particles&& resolved)
      : fluid_(std::move(fluid)),
        dem_(std::move(dem)),
        magnetic_(std::move(magnetic)),
        units_(std::make_unique<coupling_units<dimension>>(units)),
        substeps_(subcycle_count(units.time_step(), static_cast<double>(max_dem_dt))),
        dem_dt_(static_cast<Real>(units.time_step() / substeps_)),
        step_dt_(static_cast<Real>(units.time_step())) {
    init_coverage(units);
    init_magnetism();
  }

  coupled_stepper(const coupled_stepper&) = delete;
  coupled_stepper& operator=(const coupled_stepper&) = delete;
  coupled_stepper(coupled_stepper&&) noexcept = default;
  coupled_stepper& operator=(coupled_stepper&&) noexcept = default;

  /// Advances the whole system by one step (one fluid step, or one DEM step without a fluid).
  void step() {
    if constexpr (has_particles) {
      fluid_pending_ = true;
      for (int s = 0; s < substeps_; ++s) {
        dem_.step(dem_dt_, [this](particles_type& p) { particle_forces(p); });
      }
    } else {
      fluid_.step();
    }
    ++steps_;
  }

  /// Runs `steps` steps; each observer obs is called as obs(*this) after every obs.interval-th
  /// step (and after step 0, before the first step). Observers are template arguments, so the
  /// loop carries no indirect call.
  template <class... Observers>
  void run(std::size_t steps, Observers&... observers) {
    if (steps_ == 0) (notify(observers), ...);
    for (std::size_t s = 0; s < steps; ++s) {
      step();
      (maybe_notify(observers), ...);
    }
  }

  // ---- checkpoint and restart -----------------------------------------------------------------------
  /// Writes the whole state (fluid populations, particles with their moments and forces, walls,
  /// neighbour lists, integrator history, step counts) to `path` in the checkpoint format of
  /// io/checkpoint.hpp (versioned, checksummed, written atomically). docs/coupling.md lists the
  /// sections.
  void save_checkpoint(const std::filesystem::path& path) const {
    checkpoint_writer w;
    w.add_scalar("stepper.signature", signature());
    w.add_scalar("stepper.steps", static_cast<std::uint64_t>(steps_));
    w.add_scalar("stepper.magnetic_iterations", static_cast<std::int64_t>(iterations_));
    w.add_scalar("stepper.last_iterations", static_cast<std::int64_t>(report_.iterations));
    w.add_scalar("stepper.last_residual", report_.residual);
    w.add_scalar("stepper.initial_forces_done", std::uint8_t{initial_forces_done_});
    if constexpr (has_fluid) fluid_.save(w, "fluid.");
    if constexpr (has_particles) dem_.save(w, "dem.");
    if constexpr (has_magnetism) mag_pairs_->save(w, "magnetic_pairs.");
    w.write(path);
  }

  /// Restores a state written by save_checkpoint into a stepper built from the same set-up; the
  /// run then continues bit for bit as if uninterrupted. A checkpoint of another kind of stepper
  /// (dimension, components, float type) or size is refused with io_error / invalid_parameter,
  /// and this stepper is left unchanged only if the file fails validation before any section is read.
  void load_checkpoint(const std::filesystem::path& path) {
    const checkpoint_reader r(path);
    const auto sig = r.scalar<std::uint64_t>("stepper.signature");
    if (sig != signature())
      throw io_error("mrfluid: checkpoint '" + path.string() + "' was written by another kind of stepper");
    if constexpr (has_fluid) fluid_.load(r, "fluid.");
    if constexpr (has_particles) dem_.load(r, "dem.");
    if constexpr (has_magnetism) mag_pairs_->load(r, "magnetic_pairs.");
    steps_ = static_cast<std::size_t>(r.scalar<std::uint64_t>("stepper.steps"));
    iterations_ = r.scalar<std::int64_t>("stepper.magnetic_iterations");
    report_.iterations = static_cast<int>(r.scalar<std::int64_t>("stepper.last_iterations"));
    report_.residual = r.scalar<double>("stepper.last_residual");
    initial_forces_done_ = r.scalar<std::uint8_t>("stepper.initial_forces_done") != 0;
  }

  // ---- access ---------------------------------------------------------------------------------------
  [[nodiscard]] std::size_t steps() const noexcept { return steps_; }
  /// Physical time [s] (lattice steps for a pure fluid).
  [[nodiscard]] double time() const noexcept {
    if constexpr (has_particles) {
      return static_cast<double>(steps_) * static_cast<double>(step_dt_);
    } else {
      return static_cast<double>(steps_);
    }
  }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  [[nodiscard]] Real dem_time_step() const noexcept { return dem_dt_; }
  [[nodiscard]] Real time_step() const noexcept { return step_dt_; }

  [[nodiscard]] fluid_type& fluid() noexcept requires has_fluid { return fluid_; }
  [[nodiscard]] const fluid_type& fluid() const noexcept requires has_fluid { return fluid_; }
  [[nodiscard]] dem_type& dem() noexcept requires has_particles { return dem_; }
  [[nodiscard]] const dem_type& dem() const noexcept requires has_particles { return dem_; }
  [[nodiscard]] const particles_type& particles() const noexcept requires has_particles {
    return dem_.particles();
  }
  [[nodiscard]] const magnetic_type& magnetic() const noexcept requires has_magnetism { return magnetic_; }
  /// What the last moment update reported (iterations, residual, fall-back).
  [[nodiscard]] const magnetic_report& last_magnetic_report() const noexcept { return report_; }
  /// Solver iterations summed over every moment update so far.
  [[nodiscard]] long long magnetic_iterations() const noexcept { return iterations_; }
  /// The hydrodynamic loads of the last fluid step, lattice units (2D: per unit depth).
  [[nodiscard]] const hydrodynamic_loads<dimension, Real>& hydrodynamic_loads_lattice()
      const noexcept requires resolved {
    return loads_;
  }
  [[nodiscard]] const solid_coverage<dimension, Real>& coverage() const noexcept requires resolved {
    return *coverage_;
  }

 private:
  // Which components, dimension and float type wrote a checkpoint.
  static constexpr std::uint64_t signature() noexcept {
    return 0x4d52460000000000ull | (std::uint64_t(dimension) << 16) | (std::uint64_t(has_fluid) << 12) |
           (std::uint64_t(has_particles) << 8) | (std::uint64_t(has_magnetism) << 4) | sizeof(Real);
  }

  void init_magnetism() {
    if constexpr (has_magnetism) {
      const auto& p = dem_.particles();
      const Real rc = magnetic_.cutoff(p);
      const Real r_max = *std::max_element(p.radius.begin(), p.radius.end());
      mag_pairs_ = std::make_unique<verlet_list<dimension, Real>>(dem_.box(), rc, Real(0.25) * r_max);
    }
  }

  void init_coverage(const unit_converter& units) {
    lattice_extent<dimension> lat;
    const auto& ext = fluid_.extent();
    const auto& box = dem_.box();
    h_ = static_cast<Real>(units.lattice_spacing());
    for (std::size_t a = 0; a < static_cast<std::size_t>(dimension); ++a) {
      lat.n[a] = static_cast<int>(ext[a]);
      lat.periodic[a] = !fluid_.parameters().boundary[a].walls;
      const Real length = h_ * static_cast<Real>(ext[a]);
      const auto ia = static_cast<Eigen::Index>(a);
      require(std::abs(length - box.length()[ia]) <= Real(1e-9) * box.length()[ia], "box.length",
              box.length()[ia],
              "must equal the lattice extent times h (" + detail::to_text(length) + " m) along axis " +
                  std::to_string(a));
      require(lat.periodic[a] == box.periodic(static_cast<int>(a)), "box.periodic", a,
              "the particle box and the fluid lattice must be periodic along the same axes");
    }
    coverage_ = std::make_unique<solid_coverage<dimension, Real>>(lat);
    const std::size_t n = dem_.particles().size();
    x_.resize(n), r_.resize(n), v_.resize(n), w_.resize(n);
    loads_.resize(n);
  }

  // SI particle state -> lattice units, then the coverage map (no allocation once warm).
  void map_particles() {
    const auto& p = dem_.particles();
    const Real inv_h = Real(1) / h_;
    const Real inv_c = static_cast<Real>(step_dt_) * inv_h;  // 1 / (h / dt)
    const vector lower = dem_.box().lower();
    for (std::size_t i = 0; i < p.size(); ++i) {
      x_[i] = (p.position[i] - lower) * inv_h;
      r_[i] = p.radius[i] * inv_h;
      v_[i] = p.velocity[i] * inv_c;
      w_[i] = p.omega[i] * static_cast<Real>(step_dt_);
    }
    coverage_->build(x_, r_, v_, w_);
  }

  void particle_forces(particles_type& p) {
    const bool initial = !initial_forces_done_;  // dem_system's evaluation before its first step
    initial_forces_done_ = true;
    if constexpr (resolved) {
      if (fluid_pending_ && !initial) {
        map_particles();
        fluid_.step(*coverage_);
        sum_hydrodynamic_loads(*coverage_, p.size(), loads_);
        fluid_pending_ = false;
      }
    }
    if constexpr (has_magnetism) {
      mag_pairs_->update(p.position);
      report_ = magnetic_.update_moments(p, dem_.box(), mag_pairs_->pairs());
      iterations_ += report_.iterations;
      magnetic_.accumulate_forces(p, dem_.box(), mag_pairs_->pairs());
    }
    if constexpr (resolved) {
      if (!initial) add_hydrodynamic_loads(loads_, *units_, p);
    }
    if constexpr (free_draining && !overdamped_motion) hydro_.add_forces(p);
  }

  template <class O>
  void notify(O& observer) {
    observer(*this);
  }
  template <class O>
  void maybe_notify(O& observer) {
    if (observer.interval != 0 && steps_ % observer.interval == 0) observer(*this);
  }

  [[no_unique_address]] fluid_type fluid_;
  [[no_unique_address]] dem_type dem_;
  [[no_unique_address]] magnetic_type magnetic_;
  [[no_unique_address]] hydro_type hydro_;
  std::unique_ptr<coupling_units<dimension>> units_;
  std::unique_ptr<solid_coverage<dimension, Real>> coverage_;
  std::unique_ptr<verlet_list<dimension, Real>> mag_pairs_;
  hydrodynamic_loads<dimension, Real> loads_;
  std::vector<vector> x_, v_;
  std::vector<Real> r_;
  std::vector<typename particles_type::angular_vector> w_;
  magnetic_report report_{};
  long long iterations_ = 0;
  bool fluid_pending_ = false;
  bool initial_forces_done_ = false;
  std::size_t steps_ = 0;
  int substeps_ = 1;
  Real dem_dt_ = 0, step_dt_ = 1, h_ = 1;
};

}  // namespace mrfluid
