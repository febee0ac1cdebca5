// The scene planner: a physical MR-fluid scene in, the lattice and DEM parameters that simulate
// the same dimensionless physics in the fewest steps out (docs/planning.md).
//
// Why it works. The seed's scenes are Stokes flow (Re_p ~ 1e-5, Ma ~ 1e-6 at the physical
// parameters): their outcome depends on t/t_m (or Mn under shear), on the contact stiffness
// group and on the volume fraction, not on the fluid's and particles' inertia, as long as that
// inertia stays small. The planner keeps the viscosity eta, the permeabilities, the field, the
// geometry and the shear rate at their physical values and raises the inertia instead: the
// fluid density rho_f (and with it the lattice time step dt = (tau - 1/2) h^2 rho_f / (3 eta))
// and the particle density rho_p, up to the bounds on the groups that measure inertia:
//   particle Reynolds  Re_p = rho_f U_p R / eta      <= bounds.particle_reynolds
//   channel Reynolds   Re_W = rho_f v0 W / eta       <= bounds.channel_reynolds (shear)
//   lattice Mach       Ma = U_max sqrt(3) dt / h     <= bounds.mach
//   Stokes number      St = t_p / t_ref              <= bounds.stokes
//   density ratio      rho_p / rho_f                 >= bounds.min_density_ratio (explicit PSM)
//   response steps     t_p / dt                      >= bounds.min_response_steps
// and tau up to the largest value at which the chosen PSM variant's tabulated drag error
// (plan/drag_error_table.hpp) stays within bounds.drag_error. Since only inertia changes, forces,
// stresses and times come out in the real system's units unchanged (seconds of the real fluid,
// pascals); kinetic energy and momentum are the simulated ones times 1 / mass_scale().
//
// The contacts are softened so that the largest expected load (load_factor x the model's
// touching attraction) and the impact at the approach speed overlap by at most bounds.overlap R;
// the DEM step is bounds.dem_safety x Eq. 2.10 at that overlap, sub-stepped inside each fluid
// step. Without a lattice (free-draining) the overdamped integrator takes 0.15 gamma / k.
//
// Choices (plan_choices, automatic unless named): the hydrodynamics (free-draining only when the
// estimated hydrodynamic-interaction error of the free-draining model is within
// bounds.free_draining_error), the magnetic model (the cheapest whose two-body force error at the
// closest gap is within bounds.magnetic_error, against the exact two-sphere solution) and the PSM
// variant (the fastest plan among those whose drag error meets the bound). A scene that cannot
// meet a bound is refused with plan_infeasible naming the group, its value and the bound.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/units.hpp"
#include "mrfluid/magnetic/two_sphere.hpp"
#include "mrfluid/plan/dimensionless_groups.hpp"
#include "mrfluid/plan/drag_error_table.hpp"

namespace mrfluid {

/// A scene the planner cannot fit inside its bounds: parameter() names the group.
class plan_infeasible : public invalid_parameter {
 public:
  using invalid_parameter::invalid_parameter;
};

enum class duration_unit { seconds, magnetic_times, strain };
enum class hydrodynamics_choice { automatic, resolved, free_draining };
enum class magnetic_choice { automatic, fixed, mutual, tabulated, tabulated_mutual };
/// How the fluid of a shear cell starts: at rest (the plate's momentum diffuses across the gap in
/// Re_W strain units, which the channel-Reynolds bound keeps short), or in the plates' steady
/// Couette profile u_x = gamma_dot y, so that only the particles' own disturbances relax (at the
/// particle scale, in Re_p strain units): docs/planning.md measures what this allows.
enum class fluid_start { rest, couette };
[[nodiscard]] constexpr const char* to_string(fluid_start f) noexcept {
  return f == fluid_start::couette ? "couette" : "rest";
}

[[nodiscard]] constexpr const char* to_string(hydrodynamics_choice h) noexcept {
  return h == hydrodynamics_choice::resolved        ? "resolved (PSM lattice)"
         : h == hydrodynamics_choice::free_draining ? "free-draining (Stokes drag, no lattice)"
                                                    : "automatic";
}
[[nodiscard]] constexpr const char* to_string(magnetic_choice m) noexcept {
  switch (m) {
    case magnetic_choice::fixed:
      return "fixed";
    case magnetic_choice::mutual:
      return "mutual";
    case magnetic_choice::tabulated:
      return "tabulated";
    case magnetic_choice::tabulated_mutual:
      return "tabulated-mutual";
    case magnetic_choice::automatic:
      return "automatic";
  }
  return "?";
}

/// The physical scene, SI units. Defaults: the seed's 10 % chain-formation scene (Han, Feng &
/// Owen 2010, Sec. 6): iron spheres in a 0.1 Pa s carrier, mu_r = 2000, H0 = 1.33e4 A/m.
struct physical_scene {
  int dimension = 2;
  std::array<double, 3> box{237.5e-6, 100.5e-6, 0.0};  ///< lengths [m] (2D: the third is unused)
  std::size_t particles = 341;
  double radius = 1.5e-6;          ///< R [m]
  double particle_density = 7000;  ///< rho_p [kg/m^3]
  double youngs_modulus = 200e9;   ///< E of the particles [Pa] (softened by the plan)
  double poisson_ratio = 0.29;
  double friction = 0;          ///< Coulomb μ of the particle and plate contacts (0: frictionless, the seed)
  double rolling_friction = 0;  ///< rolling resistance μ_r (dem/contact/rolling_resistance.hpp); 0: none
  double viscosity = 0.1;       ///< eta [Pa s]
  double fluid_density = 1000;  ///< rho_f [kg/m^3]
  double mu_f = 4e-7 * std::numbers::pi;  ///< the carrier's permeability [H/m]
  double permeability_ratio = 2000;       ///< mu_r = mu_p / mu_f
  double field = 1.33e4;                  ///< H0 [A/m]
  double shear_rate = 0;                  ///< gamma_dot [1/s]; > 0: a shear cell, walls across the last axis
  double duration = 100e-3;               ///< how long to simulate, in `duration_in`
  duration_unit duration_in = duration_unit::seconds;
  double lattice_spacing = 0.5e-6;  ///< h [m] (the resolution R/h)
  double closest_gap = 1e-3;        ///< smallest (d - 2R)/R the scene reaches (chains: touching)
  double typical_separation = 0;    ///< nearest-neighbour centre distance [m]; 0: from the density

  [[nodiscard]] double beta() const { return clausius_mossotti(permeability_ratio); }
  /// Whether the contacts need the frictional law (tangential springs, torques).
  [[nodiscard]] bool frictional() const { return friction > 0 || rolling_friction > 0; }
  [[nodiscard]] double magnetic_time() const {
    return mrfluid::magnetic_time(viscosity, mu_f, beta(), field);
  }
  /// The gap of a shear cell W [m]: the box across its last axis.
  [[nodiscard]] double gap() const { return box[static_cast<std::size_t>(dimension - 1)]; }
  [[nodiscard]] double duration_seconds() const {
    switch (duration_in) {
      case duration_unit::magnetic_times:
        return duration * magnetic_time();
      case duration_unit::strain:
        return duration / shear_rate;
      case duration_unit::seconds:
        break;
    }
    return duration;
  }
  void validate() const;
};

/// Bounds on the simulated groups (docs/planning.md justifies each default).
struct plan_bounds {
  double particle_reynolds = 0.05;  ///< Re_p: Oseen's inertial drag correction 3/8 Re_p < 2 %
  double channel_reynolds = 0.5;    ///< Re_W (shear): momentum crosses the gap within 0.5 strain
  double mach = 0.05;               ///< Ma: compressibility error ~ Ma^2 < 0.3 %
  double stokes = 0.05;             ///< St: inertial lag of a particle, a fraction of t_ref
  double overlap = 0.01;            ///< largest contact overlap / R
  double tau_min = 0.75;            ///< the seed's tau; smaller is not needed
  double tau_max = 5.0;             ///< the largest tau with drag data
  double min_density_ratio = 3.0;   ///< rho_p / rho_f: at 1 the explicit PSM exchange is unstable
  double min_response_steps = 2.0;  ///< t_p / dt: explicit drag is stable below dt = 2 t_p
  double drag_error = 0.15;      ///< tabulated PSM drag error (the seed's pair at R = 3, tau = 0.75: 10.4 %)
  double magnetic_error = 0.10;  ///< two-body force error at the closest gap
  double free_draining_error = 0.05;   ///< estimated hydrodynamic-interaction error of free draining
  double dem_safety = 0.1;             ///< DEM step / Eq. 2.10 (the seed's)
  int max_substeps = 64;               ///< DEM sub-steps per fluid step
  double load_factor = 6.0;            ///< largest load / touching-pair force (point dipoles)
  double load_factor_tabulated = 1.5;  ///< the same for the tabulated models
};

/// What to choose; automatic slots are decided by the planner.
struct plan_choices {
  hydrodynamics_choice hydrodynamics = hydrodynamics_choice::automatic;
  magnetic_choice magnetic = magnetic_choice::automatic;
  std::optional<psm_variant> collision;  ///< empty: the fastest within the drag bound
  double acceleration = 0;               ///< time step / the seed's step; 0: the largest the bounds allow
  /// Shear cells: the magnetic interaction is periodic across the plates too (the seed's RVE,
  /// Sec. 6.2), so chains spanning the gap are held against both plates; false: magnetism sees
  /// the walls as the contacts do.
  bool magnetism_across_plates = true;
  /// Shear cells: the fluid's start (fluid_start: at rest, or in the plates' Couette profile).
  fluid_start start_fluid = fluid_start::rest;
};

/// The largest DEM step factor (step / Eq. 2.10) whose collisions keep their energy: measured in
/// docs/charts.md (DEM stability map), elastic collisions gain energy from 0.4 of the critical step
/// with central differences and from 0.3 with collision sub-stepping, damped ones from 0.8, all
/// without blowing up (the library stops the blow-ups only). Above it the planner warns.
inline constexpr double accurate_dem_step_factor = 0.3;

/// Cost per unit of work on one core, used to predict the wall time (docs/planning.md: measured).
struct cost_model {
  double ns_per_node_step = 10.0;  ///< plain PSM/BGK node update (TRT: x trt_factor)
  double trt_factor = 1.08;
  double ns_per_covered_node = 55.0;   ///< coverage map + solid collision, per covered node
  double ns_per_particle_step = 35.0;  ///< contacts + magnetism + integration, per particle-step
};

/// One dimensionless group as planned: its physical value, the simulated one and the bound.
struct planned_group {
  std::string name;
  double physical = 0;
  double simulated = 0;
  double bound = 0;   ///< NaN: no bound
  bool upper = true;  ///< the bound is an upper one
};

/// The plan: everything a run needs, and the record that every output file carries.
struct scene_plan {
  physical_scene scene;
  plan_bounds bounds;
  hydrodynamics_choice hydrodynamics = hydrodynamics_choice::resolved;
  magnetic_choice magnetic = magnetic_choice::mutual;
  psm_variant collision = psm_variant::trt_superposition;
  bool magnetism_across_plates = true;          ///< (shear) magnetism periodic across the plates
  fluid_start start_fluid = fluid_start::rest;  ///< (shear) the fluid's start
  double tau = 0.75;
  double time_step = 0;            ///< [s] per step (fluid step; DEM step when free-draining)
  double reference_time_step = 0;  ///< the seed's step: tau = 0.75 at the physical rho_f
  double acceleration = 1;         ///< time_step / reference_time_step
  double fluid_density = 0;        ///< simulated rho_f [kg/m^3]
  double particle_density = 0;     ///< simulated rho_p [kg/m^3]
  double youngs_modulus = 0;       ///< softened E [Pa]
  double dem_time_step = 0;        ///< [s]
  int substeps = 1;
  double touching_force = 0;  ///< the model's touching-pair attraction [N]
  double max_load = 0;        ///< load_factor x touching_force [N]
  double particle_speed = 0;  ///< expected largest particle speed U_p [m/s]
  double max_speed = 0;       ///< U_max: max(U_p, v0) [m/s]
  double drag_error = 0, magnetic_error = 0, free_draining_error = 0;
  std::size_t nodes = 0;
  std::size_t steps = 0;
  double predicted_wall_seconds = 0;
  std::string binding;  ///< the group that limits the step
  std::vector<planned_group> groups;
  std::vector<std::string> reasons;  ///< why each choice was made

  [[nodiscard]] bool resolved() const noexcept { return hydrodynamics == hydrodynamics_choice::resolved; }
  /// Simulated / physical particle mass: divide kinetic energies and momenta by it.
  [[nodiscard]] double mass_scale() const noexcept { return particle_density / scene.particle_density; }
  [[nodiscard]] double kinetic_energy_to_real(double simulated_joules) const noexcept {
    return simulated_joules / mass_scale();
  }
  /// The fluid's unit converter (h, tau, the simulated nu and rho_f).
  [[nodiscard]] unit_converter units() const {
    return unit_converter(scene.lattice_spacing, tau, scene.viscosity / fluid_density, fluid_density);
  }
  /// Lattice nodes along axis a: round(L_a / h).
  [[nodiscard]] std::size_t extent(int axis) const {
    return static_cast<std::size_t>(
        std::lround(scene.box[static_cast<std::size_t>(axis)] / scene.lattice_spacing));
  }
  /// Lattice velocity and force units: U [m/s] = u_lattice h / dt, F [N] = F_lattice rho h^4 / dt^2.
  [[nodiscard]] double velocity_scale() const noexcept { return scene.lattice_spacing / time_step; }
  [[nodiscard]] double force_scale() const noexcept {
    const double h = scene.lattice_spacing;
    return fluid_density * h * h * h * h / (time_step * time_step);
  }
  /// The predicted wall time with another cost model (e.g. one measured on the first steps).
  [[nodiscard]] double predict_wall_seconds(const cost_model& c) const;

  /// The plan as a table for people (groups: physical, simulated, bound; choices; steps; time).
  void print(std::ostream& os) const;
  /// The plan as "prefix key = value" lines, for the head of every output file.
  void write_record(std::ostream& os, const std::string& prefix = "# plan.") const;
};

scene_plan plan_scene(const physical_scene& scene, const plan_bounds& bounds = {},
                      const plan_choices& choices = {}, const cost_model& costs = {});

// ---------------------------------------------------------------------------------------------
// implementation

inline void physical_scene::validate() const {
  require(dimension == 2 || dimension == 3, "scene.dimension", dimension, "must be 2 or 3");
  for (int a = 0; a < dimension; ++a)
    require(std::isfinite(box[static_cast<std::size_t>(a)]) && box[static_cast<std::size_t>(a)] > 0,
            "scene.box[" + std::to_string(a) + "]", box[static_cast<std::size_t>(a)], "must be positive [m]");
  require(particles > 0, "scene.particles", particles, "must be at least 1");
  auto positive = [](const char* name, double v, const char* unit) {
    require(std::isfinite(v) && v > 0, name, v, std::string("must be positive and finite ") + unit);
  };
  positive("scene.radius", radius, "[m]");
  positive("scene.particle_density", particle_density, "[kg/m^3]");
  positive("scene.youngs_modulus", youngs_modulus, "[Pa]");
  positive("scene.viscosity", viscosity, "[Pa s]");
  positive("scene.fluid_density", fluid_density, "[kg/m^3]");
  positive("scene.mu_f", mu_f, "[H/m]");
  positive("scene.field", field, "[A/m]");
  require(std::isfinite(lattice_spacing) && lattice_spacing >= 0, "scene.lattice_spacing", lattice_spacing,
          "must be positive [m], or 0 to let the planner choose the resolution");
  positive("scene.duration", duration, "");
  require(permeability_ratio > 1.0 && std::isfinite(permeability_ratio), "scene.permeability_ratio",
          permeability_ratio, "must exceed 1 (paramagnetic particles form chains)");
  require(poisson_ratio > -1.0 && poisson_ratio < 0.5, "scene.poisson_ratio", poisson_ratio,
          "must be in (-1, 0.5)");
  require(shear_rate >= 0 && std::isfinite(shear_rate), "scene.shear_rate", shear_rate, "must be >= 0 [1/s]");
  require(friction >= 0 && std::isfinite(friction), "scene.friction", friction, "must be >= 0 and finite");
  require(rolling_friction >= 0 && std::isfinite(rolling_friction), "scene.rolling_friction",
          rolling_friction, "must be >= 0 and finite");
  require(duration_in != duration_unit::strain || shear_rate > 0, "scene.duration_in", "strain",
          "needs a shear rate > 0");
  require(closest_gap >= 0, "scene.closest_gap", closest_gap, "must be >= 0 (touching: 0)");
  require(typical_separation >= 0, "scene.typical_separation", typical_separation, "must be >= 0 [m]");
}

namespace detail {

/// The DEM step of a frictional scene over the frictionless one: the tangential spring k_t on the
/// contact point's (2/7) m* (dem/contact/frictional.hpp) is stiffer than the normal one on m* by
/// 3.5 k_t / S_n = 3.5 * 2 (1 - ν) / (2 - ν) (Hertz-Mindlin, pairs and rigid plates alike), the
/// rolling spring by 5.625 μ_r² (k_r = 2.25 μ_r² R*² S_n on (2/5) m* R*²).
inline double frictional_step_factor(const physical_scene& s) {
  if (!s.frictional()) return 1.0;
  const double nu = s.poisson_ratio;
  const double stiffer =
      std::max({1.0, 3.5 * 2 * (1 - nu) / (2 - nu), 5.625 * s.rolling_friction * s.rolling_friction});
  return 1.0 / std::sqrt(stiffer);
}

inline void refuse(const std::string& group, double value, double bound, const std::string& why) {
  throw plan_infeasible(group, "mrfluid: plan refused: " + group + " = " + detail::to_text(value) +
                                   (why.empty() ? std::string() : " " + why) + " (bound " +
                                   detail::to_text(bound) + ")");
}

// The two-body force error of each magnetic model at the closest gap, against the exact solution.
struct magnetic_errors {
  double fixed, mutual, tabulated, exact_factor;  // exact_factor: F_exact / F_fixed
};
inline magnetic_errors magnetic_model_errors(double mu_r, double closest_gap) {
  const double u = 2.0 + std::max(closest_gap, 0.0);  // the solver and the table reach touching
  const double exact = two_sphere_solver(mu_r).solve(u).f_par;
  const double beta = clausius_mossotti(mu_r);
  // The table interpolates to ~3e-6 from touching to r_t (docs/two_sphere.md).
  return {std::abs(1.0 / exact - 1.0), std::abs(mutual_pair_factor(beta, u) / exact - 1.0), 1e-6, exact};
}

inline double nearest_neighbour_distance(const physical_scene& s) {
  if (s.typical_separation > 0) return s.typical_separation;
  double volume = 1;
  for (int a = 0; a < s.dimension; ++a) volume *= s.box[static_cast<std::size_t>(a)];
  const double n = static_cast<double>(s.particles) / volume;
  // mean nearest-neighbour distance of uniformly random points (Chandrasekhar 1943)
  return s.dimension == 2 ? 0.5 / std::sqrt(n) : 0.5540 * std::cbrt(1.0 / n);
}

}  // namespace detail

inline double scene_plan::predict_wall_seconds(const cost_model& c) const {
  const double n = static_cast<double>(scene.particles);
  double per_step = c.ns_per_particle_step * n * substeps;
  if (resolved()) {
    const double rh = scene.radius / scene.lattice_spacing;
    const double covered = std::pow(std::numbers::pi, scene.dimension == 2 ? 1.0 : 4.0 / 3.0) *
                           std::pow(rh + 1.0, scene.dimension);
    per_step += c.ns_per_node_step * (uses_trt(collision) ? c.trt_factor : 1.0) * static_cast<double>(nodes) +
                c.ns_per_covered_node * covered * n;
  }
  return 1e-9 * per_step * static_cast<double>(steps);
}

namespace detail {
scene_plan plan_at_resolution(const physical_scene& s, const plan_bounds& b, const plan_choices& c,
                              const cost_model& costs);
}  // namespace detail

/// The resolution, when the scene leaves it open (lattice_spacing = 0): the fastest plan among
/// the resolutions with drag data, R/h = 3 (the seed's) and 8, that meets every bound.
inline scene_plan plan_scene(const physical_scene& s, const plan_bounds& b, const plan_choices& c,
                             const cost_model& costs) {
  s.validate();
  if (s.lattice_spacing > 0) return detail::plan_at_resolution(s, b, c, costs);
  std::optional<scene_plan> best;
  std::optional<plan_infeasible> first_refusal;
  for (const double radius_in_cells : {3.0, 8.0}) {
    physical_scene at = s;
    at.lattice_spacing = s.radius / radius_in_cells;
    try {
      auto p = detail::plan_at_resolution(at, b, c, costs);
      if (!best || p.predicted_wall_seconds < best->predicted_wall_seconds) best = std::move(p);
    } catch (const plan_infeasible& e) {
      if (!first_refusal) first_refusal = e;
    }
  }
  if (!best) throw *first_refusal;
  best->reasons.emplace_back(
      "resolution R/h = " + detail::to_text(best->scene.radius / best->scene.lattice_spacing) +
      ": the fastest of R/h = 3 and 8 (the drag data) within the bounds");
  return *best;
}

inline scene_plan detail::plan_at_resolution(const physical_scene& s, const plan_bounds& b,
                                             const plan_choices& c, const cost_model& costs) {
  constexpr double pi = std::numbers::pi;
  scene_plan p;
  p.scene = s;
  p.bounds = b;
  const double R = s.radius, eta = s.viscosity, h = s.lattice_spacing, beta = s.beta();
  const double t_m = s.magnetic_time();
  const double v0 = s.shear_rate * s.gap();  // the moving plate
  const double t_ref = s.shear_rate > 0 ? std::min(t_m, 1.0 / s.shear_rate) : t_m;
  const double gamma = 6 * pi * eta * R;
  p.reference_time_step = 0.25 * h * h * s.fluid_density / (3 * eta);

  // ---- hydrodynamics ---------------------------------------------------------------------------
  // Free draining drops the hydrodynamic interaction: its leading (Rotne-Prager) correction to the
  // relative mobility of two spheres is 3R/(2r); weighted over an approach (t ~ r^5, the time is
  // spent far out) it changes an aggregation time by ~15R/(8 r0), r0 the starting distance.
  const double d_nn = detail::nearest_neighbour_distance(s);
  p.free_draining_error = s.particles > 1 ? 15.0 * R / (8.0 * d_nn) : 0.0;
  p.hydrodynamics = c.hydrodynamics;
  if (p.hydrodynamics == hydrodynamics_choice::automatic) {
    const bool fd = s.shear_rate == 0 && p.free_draining_error <= b.free_draining_error;
    p.hydrodynamics = fd ? hydrodynamics_choice::free_draining : hydrodynamics_choice::resolved;
    char why[256];
    std::snprintf(
        why, sizeof why,
        "hydrodynamics %s: the hydrodynamic interaction free draining leaves out is ~15R/(8 r_nn) = "
        "%.3g (r_nn = %.3g R), bound %.3g%s",
        fd ? "free-draining" : "resolved", p.free_draining_error, d_nn / R, b.free_draining_error,
        s.shear_rate > 0 ? "; a shear flow needs the lattice" : "");
    p.reasons.emplace_back(why);
  } else {
    p.reasons.emplace_back(std::string("hydrodynamics ") + to_string(p.hydrodynamics) +
                           ": chosen by the user");
  }
  if (p.hydrodynamics == hydrodynamics_choice::free_draining && s.shear_rate > 0)
    throw plan_infeasible("hydrodynamics", "mrfluid: plan refused: a sheared scene needs the resolved fluid");

  // ---- magnetic model --------------------------------------------------------------------------
  const auto me = detail::magnetic_model_errors(s.permeability_ratio, s.closest_gap);
  auto error_of = [&](magnetic_choice m) {
    return m == magnetic_choice::fixed ? me.fixed : m == magnetic_choice::mutual ? me.mutual : me.tabulated;
  };
  p.magnetic = c.magnetic;
  p.magnetism_across_plates = c.magnetism_across_plates;
  if (c.start_fluid == fluid_start::couette && !(s.shear_rate > 0))
    throw invalid_parameter("fluid_start",
                            "mrfluid: fluid_start = couette needs a shear cell (shear_rate > 0, got " +
                                detail::to_text(s.shear_rate) + ")");
  p.start_fluid = c.start_fluid;
  if (s.shear_rate > 0)
    p.reasons.emplace_back(c.start_fluid == fluid_start::couette
                               ? "fluid started in the plates' Couette profile (chosen by the user)"
                               : "fluid started at rest");
  if (s.shear_rate > 0)
    p.reasons.emplace_back(c.magnetism_across_plates
                               ? "magnetism periodic across the plates (the seed's RVE, Sec. 6.2)"
                               : "magnetism bounded by the plates (chosen by the user)");
  if (p.magnetic == magnetic_choice::automatic) {
    // cheapest first: fixed moments, mutual (a Gauss-Seidel solve), tabulated (a table lookup per
    // near pair and a stiffer contact), tabulated with mutual moments
    for (const auto m : {magnetic_choice::fixed, magnetic_choice::mutual, magnetic_choice::tabulated}) {
      if (error_of(m) <= b.magnetic_error) {
        p.magnetic = m;
        break;
      }
    }
    if (p.magnetic == magnetic_choice::automatic) p.magnetic = magnetic_choice::tabulated;
    char why[256];
    std::snprintf(why, sizeof why,
                  "magnetic model %s: two-body force error at gap %.3g R: fixed %.3g, mutual %.3g, tabulated "
                  "%.0e (bound %.3g)",
                  to_string(p.magnetic), s.closest_gap, me.fixed, me.mutual, me.tabulated, b.magnetic_error);
    p.reasons.emplace_back(why);
  } else {
    p.reasons.emplace_back(std::string("magnetic model ") + to_string(p.magnetic) + ": chosen by the user");
  }
  p.magnetic_error = error_of(p.magnetic);
  if (p.magnetic_error > b.magnetic_error)
    p.reasons.emplace_back(
        "warning: the chosen magnetic model's two-body error at the closest gap exceeds the bound");
  const bool tabulated =
      p.magnetic == magnetic_choice::tabulated || p.magnetic == magnetic_choice::tabulated_mutual;
  const double f_fixed = touching_force_fixed(s.mu_f, R, beta, s.field);
  p.touching_force = p.magnetic == magnetic_choice::fixed ? f_fixed
                     : tabulated                          ? f_fixed * me.exact_factor
                                                          : f_fixed * mutual_pair_factor(beta, 2.0);
  p.max_load = (tabulated ? b.load_factor_tabulated : b.load_factor) * p.touching_force;
  p.particle_speed = p.touching_force / gamma + s.shear_rate * R;
  p.max_speed = std::max(p.particle_speed, v0);

  // ---- the physical groups must already be Stokes flow -------------------------------------------
  const double re_p_phys = reynolds_number(s.fluid_density, p.particle_speed, R, eta);
  const double re_w_phys = reynolds_number(s.fluid_density, v0, s.gap(), eta);
  const double st_phys = particle_response_time(s.particle_density, R, eta) / t_ref;
  if (re_p_phys > b.particle_reynolds)
    detail::refuse("particle Reynolds number", re_p_phys, b.particle_reynolds, "at the physical parameters");
  if (s.shear_rate > 0 && re_w_phys > b.channel_reynolds)
    detail::refuse("channel Reynolds number", re_w_phys, b.channel_reynolds, "at the physical parameters");
  if (st_phys > b.stokes) detail::refuse("Stokes number", st_phys, b.stokes, "at the physical parameters");

  // ---- contacts: softened modulus for the overlap bound ------------------------------------------
  const double r_star = 0.5 * R, delta = b.overlap * R, nu_p = s.poisson_ratio;
  const double e_star_real = s.youngs_modulus / (2 * (1 - nu_p * nu_p));
  auto plan_contacts = [&](double rho_p) {
    const double m_star = 0.5 * rho_p * 4.0 / 3.0 * pi * R * R * R;
    const double e_static = p.max_load / (4.0 / 3.0 * std::sqrt(r_star) * std::pow(delta, 1.5));
    const double v_rel =
        2 * p.particle_speed;  // both spheres approach at U_p (undamped impact: an upper bound)
    const double e_impact =
        p.resolved() ? 15 * m_star * v_rel * v_rel / (16 * std::sqrt(r_star) * std::pow(delta, 2.5)) : 0.0;
    const double e_star = std::min(e_star_real, std::max(e_static, e_impact));
    const double k_t = 2 * e_star * std::sqrt(r_star * delta);  // Hertz tangent stiffness at delta
    const double overlap_static = std::pow(p.max_load / (4.0 / 3.0 * e_star * std::sqrt(r_star)), 2.0 / 3.0);
    const double overlap_impact =
        p.resolved() ? std::pow(15 * m_star * v_rel * v_rel / (16 * e_star * std::sqrt(r_star)), 0.4) : 0.0;
    struct out {
      double e_star, k_t, m_star, overlap;
    };
    return out{e_star, k_t, m_star, std::max(overlap_static, overlap_impact) / R};
  };

  const std::size_t steps_guard = std::numeric_limits<std::size_t>::max() / 2;
  const double duration = s.duration_seconds();
  p.nodes = 1;
  for (int a = 0; a < s.dimension; ++a) p.nodes *= p.extent(a);

  if (!p.resolved()) {
    // ---- free draining: overdamped particles, no lattice ------------------------------------------
    p.fluid_density = s.fluid_density;
    p.particle_density = s.particle_density;
    const auto ct = plan_contacts(s.particle_density);
    const double k = 1.5 * p.max_load / delta;  // dF/d(delta) of the Hertz law at delta
    // explicit Euler of dx/dt = F/gamma is stable for dt < 2 gamma / lambda_max, lambda_max ~ 9k in
    // a close-packed 2D cluster (4k along a chain): 0.15 gamma/k keeps a margin
    const double dt_max = 0.15 * gamma / std::max(k, ct.k_t);
    p.time_step = c.acceleration > 0 ? c.acceleration * p.reference_time_step : dt_max;
    if (p.time_step > dt_max * (1 + 1e-9))
      detail::refuse("acceleration", c.acceleration, dt_max / p.reference_time_step,
                     "exceeds the overdamped contact step 0.15 gamma / k");
    p.binding = "overdamped contact step 0.15 gamma / k";
    p.dem_time_step = p.time_step;
    p.substeps = 1;
    p.youngs_modulus = 2 * ct.e_star * (1 - nu_p * nu_p);
    p.nodes = 0;
    p.groups = {{"magnetic time t_m [s]", t_m, t_m, std::nan(""), true},
                {"particle Reynolds Re_p (Stokes drag assumes 0)", re_p_phys, 0, b.particle_reynolds, true},
                {"Stokes number St (overdamped: 0)", st_phys, 0, b.stokes, true},
                {"overlap / R", 0, ct.overlap, b.overlap, true},
                {"free-draining HI error", p.free_draining_error, p.free_draining_error,
                 b.free_draining_error, true}};
  } else {
    // ---- resolved: the inertia limits ----------------------------------------------------------------
    const double rho_re = b.particle_reynolds * eta / (p.particle_speed * R);
    const double rho_w = s.shear_rate > 0 ? b.channel_reynolds * eta / (v0 * s.gap()) : rho_re;
    const double rho_st = b.stokes * t_ref * 9 * eta / (2 * R * R);  // rho_p at St = bound
    const double rho_f_cap = std::min({rho_re, rho_w, rho_st / b.min_density_ratio});
    if (rho_f_cap < s.fluid_density)
      detail::refuse("density ratio rho_p / rho_f", rho_st / s.fluid_density, b.min_density_ratio,
                     "at the Stokes-number bound");
    const double dt_ma = b.mach * h / (std::sqrt(3.0) * p.max_speed);
    const double dt_resp = particle_response_time(rho_st, R, eta) / b.min_response_steps;
    const double rh = R / h;

    // the PSM variant: the fastest plan among those within the drag bound. Only the seed's solid
    // operator is a candidate: the superposition operator, the most accurate for fixed particles,
    // lets the hydrodynamic force on a free particle grow step by step (an odd-even instability
    // of the explicit exchange, measured at density ratios 1.5-30; docs/planning.md).
    const std::vector<psm_variant> candidates =
        c.collision ? std::vector<psm_variant>{*c.collision}
                    : std::vector<psm_variant>{psm_variant::bgk_seed, psm_variant::trt_seed};
    bool found = false;
    double best_dt = 0, best_tau_hi = 0;
    std::string best_binding;
    for (const auto v : candidates) {
      const double tau_hi = largest_tau_within(v, rh, b.drag_error, b.tau_min, b.tau_max);
      if (tau_hi < b.tau_min) continue;
      const double dt_rho = (tau_hi - 0.5) * h * h * rho_f_cap / (3 * eta);
      double dt = std::min({dt_ma, dt_rho, dt_resp});
      std::string why = dt == dt_ma           ? "lattice Mach number"
                        : dt == dt_resp       ? "response steps t_p / dt"
                        : rho_f_cap == rho_re ? "particle Reynolds number"
                        : rho_f_cap == rho_w  ? "channel Reynolds number"
                                              : "Stokes number";
      if (dt == dt_rho && tau_hi < b.tau_max) why += " and the drag-error bound on tau";
      // TRT costs more per node: compare plans by their wall time per simulated second
      const double cost = (uses_trt(v) ? costs.trt_factor : 1.0) / dt;
      if (!found || cost < (uses_trt(p.collision) ? costs.trt_factor : 1.0) / best_dt * (1 - 1e-12)) {
        found = true;
        p.collision = v;
        best_dt = dt;
        best_tau_hi = tau_hi;
        best_binding = why;
      }
    }
    if (!found)
      detail::refuse("PSM drag error", psm_drag_error(candidates.front(), rh, b.tau_min), b.drag_error,
                     "at R/h = " + detail::to_text(rh) + " and tau = " + detail::to_text(b.tau_min));
    p.binding = best_binding;
    p.time_step = best_dt;
    if (c.acceleration > 0) {
      p.time_step = c.acceleration * p.reference_time_step;
      if (p.time_step > best_dt * (1 + 1e-9))
        detail::refuse("acceleration", c.acceleration, best_dt / p.reference_time_step,
                       "exceeds the largest the bounds allow (limited by the " + best_binding + ")");
      p.binding = "the requested acceleration";
    }
    // tau first (numerics), then the fluid density (physics): keep rho_f as low as the step allows
    p.tau = std::clamp(0.5 + 3 * eta * p.time_step / (h * h * s.fluid_density), b.tau_min, best_tau_hi);
    p.fluid_density = 3 * eta * p.time_step / ((p.tau - 0.5) * h * h);
    p.particle_density = std::max({s.particle_density, b.min_density_ratio * p.fluid_density,
                                   b.min_response_steps * p.time_step * 9 * eta / (2 * R * R)});
    p.drag_error = psm_drag_error(p.collision, rh, p.tau);
    if (p.collision == psm_variant::bgk_superposition || p.collision == psm_variant::trt_superposition)
      p.reasons.emplace_back("warning: the superposition operator is unstable for freely moving particles");
    char why[200];
    std::snprintf(why, sizeof why,
                  "PSM variant %s: tabulated drag error %.3g at R/h = %.3g, tau = %.3g (bound %.3g)",
                  std::string(to_string(p.collision)).c_str(), p.drag_error, rh, p.tau, b.drag_error);
    p.reasons.emplace_back(why);

    const auto ct = plan_contacts(p.particle_density);
    p.youngs_modulus = 2 * ct.e_star * (1 - nu_p * nu_p);
    p.dem_time_step = b.dem_safety * 2 * std::sqrt(ct.m_star / ct.k_t) * detail::frictional_step_factor(s);
    p.substeps = static_cast<int>(std::ceil(p.time_step / p.dem_time_step * (1 - 1e-12)));
    if (p.substeps > b.max_substeps)
      detail::refuse("DEM sub-steps per fluid step", p.substeps, b.max_substeps,
                     "(the contacts are too stiff for the fluid step)");
    p.dem_time_step = p.time_step / p.substeps;
    if (b.dem_safety > accurate_dem_step_factor) {
      std::snprintf(why, sizeof why,
                    "warning: dem_safety = %.3g is above %.3g of the critical step: collisions there gain "
                    "energy without blowing up (docs/charts.md, DEM stability map)",
                    b.dem_safety, accurate_dem_step_factor);
      p.reasons.emplace_back(why);
    }

    const double t_p = particle_response_time(p.particle_density, R, eta);
    const double dt_phys = p.reference_time_step;
    p.groups = {{"magnetic time t_m [s]", t_m, t_m, std::nan(""), true},
                {"particle Reynolds Re_p", re_p_phys,
                 reynolds_number(p.fluid_density, p.particle_speed, R, eta), b.particle_reynolds, true},
                {"lattice Mach Ma", lattice_mach_number(p.max_speed, h, dt_phys),
                 lattice_mach_number(p.max_speed, h, p.time_step), b.mach, true},
                {"Stokes number St = t_p / t_ref", st_phys, t_p / t_ref, b.stokes, true},
                {"density ratio rho_p / rho_f", s.particle_density / s.fluid_density,
                 p.particle_density / p.fluid_density, b.min_density_ratio, false},
                {"response steps t_p / dt", particle_response_time(s.particle_density, R, eta) / dt_phys,
                 t_p / p.time_step, b.min_response_steps, false},
                {"overlap / R", 0, ct.overlap, b.overlap, true},
                {"DEM sub-steps per fluid step", 1, static_cast<double>(p.substeps),
                 static_cast<double>(b.max_substeps), true},
                {"tau", 0.75, p.tau, b.tau_max, true},
                {"PSM drag error", psm_drag_error(psm_variant::bgk_seed, rh, 0.75), p.drag_error,
                 b.drag_error, true}};
    if (s.shear_rate > 0) {
      p.groups.insert(p.groups.begin() + 1,
                      {"Mason number Mn", mason_number(eta, s.shear_rate, s.mu_f, beta, s.field),
                       mason_number(eta, s.shear_rate, s.mu_f, beta, s.field), std::nan(""), true});
      p.groups.insert(p.groups.begin() + 3,
                      {"channel Reynolds Re_W", re_w_phys, reynolds_number(p.fluid_density, v0, s.gap(), eta),
                       b.channel_reynolds, true});
    }
    for (const auto& g : p.groups) {  // the plan must meet every bound it reports
      if (std::isnan(g.bound)) continue;
      const bool ok = g.upper ? g.simulated <= g.bound * (1 + 1e-9) : g.simulated >= g.bound * (1 - 1e-9);
      if (!ok) detail::refuse(g.name, g.simulated, g.bound, "in the plan");
    }
  }
  p.acceleration = p.time_step / p.reference_time_step;
  const double steps = std::ceil(duration / p.time_step * (1 - 1e-12));
  p.steps = steps < static_cast<double>(steps_guard) ? static_cast<std::size_t>(steps) : steps_guard;
  p.predicted_wall_seconds = p.predict_wall_seconds(costs);
  return p;
}

inline void scene_plan::print(std::ostream& os) const {
  char line[256];
  auto put = [&](const char* fmt, auto... v) {
    std::snprintf(line, sizeof line, fmt, v...);
    os << line;
  };
  put("plan: %s, %zu particles, R = %.3g m, H0 = %.4g A/m, mu_r = %.4g, eta = %.3g Pa s%s\n",
      scene.dimension == 2 ? "2D" : "3D", scene.particles, scene.radius, scene.field,
      scene.permeability_ratio, scene.viscosity, scene.shear_rate > 0 ? ", sheared" : "");
  put("  %-36s %12s %12s %12s\n", "group", "physical", "simulated", "bound");
  for (const auto& g : groups) {
    if (std::isnan(g.bound)) {
      put("  %-36s %12.4g %12.4g %12s\n", g.name.c_str(), g.physical, g.simulated, "-");
    } else {
      put("  %-36s %12.4g %12.4g %11s%.4g\n", g.name.c_str(), g.physical, g.simulated,
          g.upper ? "<= " : ">= ", g.bound);
    }
  }
  for (const auto& r : reasons) os << "  " << r << '\n';
  if (resolved()) {
    put("  lattice %zu nodes, h = %.4g m, tau = %.4g, rho_f = %.4g kg/m^3 (x %.4g), rho_p = %.4g kg/m^3 (x "
        "%.4g)\n",
        nodes, scene.lattice_spacing, tau, fluid_density, fluid_density / scene.fluid_density,
        particle_density, mass_scale());
    put("  velocity unit h/dt = %.4g m/s, force unit rho h^4/dt^2 = %.4g N\n", velocity_scale(),
        force_scale());
  }
  put("  E = %.4g Pa (physical %.4g Pa), DEM step %.4g s, %d sub-step(s)\n", youngs_modulus,
      scene.youngs_modulus, dem_time_step, substeps);
  put("  step %.4g s = %.4g x the seed's %.4g s (limited by the %s)\n", time_step, acceleration,
      reference_time_step, binding.c_str());
  put("  %.4g s physical = %zu steps; predicted wall time %.4g s on one core\n", scene.duration_seconds(),
      steps, predicted_wall_seconds);
}

inline void scene_plan::write_record(std::ostream& os, const std::string& prefix) const {
  char v[64];
  auto put = [&](const char* key, double x) {
    std::snprintf(v, sizeof v, "%.10g", x);
    os << prefix << key << " = " << v << '\n';
  };
  os << prefix << "hydrodynamics = " << to_string(hydrodynamics) << '\n';
  os << prefix << "magnetic_model = " << to_string(magnetic) << '\n';
  if (resolved()) os << prefix << "collision = " << to_string(collision) << '\n';
  put("box_x_m", scene.box[0]);
  put("box_y_m", scene.box[1]);
  if (scene.dimension == 3) put("box_z_m", scene.box[2]);
  put("radius_m", scene.radius);
  put("field_A_m", scene.field);
  put("viscosity_Pa_s", scene.viscosity);
  if (scene.shear_rate > 0) put("shear_rate_1_s", scene.shear_rate);
  if (scene.shear_rate > 0) put("magnetism_across_plates", magnetism_across_plates ? 1 : 0);
  if (scene.shear_rate > 0) os << prefix << "fluid_start = " << to_string(start_fluid) << '\n';
  if (scene.frictional()) put("friction", scene.friction), put("rolling_friction", scene.rolling_friction);
  put("lattice_spacing_m", scene.lattice_spacing);
  put("tau", tau);
  put("time_step_s", time_step);
  put("acceleration", acceleration);
  put("fluid_density_kg_m3", fluid_density);
  put("particle_density_kg_m3", particle_density);
  put("mass_scale", mass_scale());
  put("youngs_modulus_Pa", youngs_modulus);
  put("dem_time_step_s", dem_time_step);
  put("substeps", substeps);
  put("steps", static_cast<double>(steps));
  put("magnetic_time_s", scene.magnetic_time());
  for (const auto& g : groups) {
    std::string key = "group." + g.name;
    for (auto& ch : key)
      if (ch == ' ') ch = '_';
    put((key + ".simulated").c_str(), g.simulated);
  }
}

}  // namespace mrfluid
