// Test support: two spheres on the field axis, run from a scene_plan until they touch; the
// aggregation time (centre distance 3R -> 2.02R) is the observable of the planner's invariance
// and closed-form tests.
#pragma once

#include <cmath>
#include <stdexcept>

#include "mrfluid/coupling/coupled_stepper.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/integrate/overdamped.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/observe/wall_stress.hpp"
#include "mrfluid/plan/planned_stepper.hpp"

namespace mrfluid::test {

inline constexpr double pair_start = 3.0;  // r0 / R
inline constexpr double pair_end = 2.02;   // r1 / R: the observable ends just before contact

/// The pair scene: 2D, R = 3 h, a periodic 21R x 21R box (images beyond the magnetic cutoff).
inline physical_scene pair_scene() {
  physical_scene s;
  s.particles = 2;
  s.box = {64 * s.lattice_spacing, 64 * s.lattice_spacing, 0};
  s.typical_separation = pair_start * s.radius;
  s.duration = 20;  // magnetic times: the free-draining mutual pair needs 3.8 t_m, the resolved ~2x
  s.duration_in = duration_unit::magnetic_times;
  return s;
}

inline mutual_dipole<2> pair_magnet(const scene_plan& plan) {
  // r_c = 8 R reaches the partner (3R) but no periodic image (>= 17R away)
  return mutual_dipole<2>({planned_magnetism<2>(plan), 8.0, 0.0, on_failure::throw_error},
                          gauss_seidel{{1e-9, 200}});
}

inline particle_set<2> pair_particles(const scene_plan& plan) {
  const double R = plan.scene.radius, x = 0.5 * plan.scene.box[0], y = 0.5 * plan.scene.box[1];
  particle_set<2> p;
  p.add(Eigen::Vector2d(x, y - 0.5 * pair_start * R), R, plan.particle_density);
  p.add(Eigen::Vector2d(x, y + 0.5 * pair_start * R), R, plan.particle_density);
  return p;
}

// Steps until the centres are pair_end R apart; the time, interpolated linearly inside the last step.
template <class Stepper>
double run_to_contact(Stepper& s, double R, std::size_t max_steps) {
  auto distance = [&] {
    const auto& p = s.particles();
    return s.dem().box().minimum_image(p.position[0], p.position[1]).norm() / R;
  };
  double d_prev = distance(), t_prev = s.time();
  for (std::size_t k = 0; k < max_steps; ++k) {
    s.step();
    const double d = distance();
    if (d <= pair_end) return t_prev + (s.time() - t_prev) * (d_prev - pair_end) / (d_prev - d);
    d_prev = d;
    t_prev = s.time();
  }
  throw std::runtime_error("pair did not aggregate within max_steps");
}

/// The PSM variant these scenes plan (the seed's pair on BGK at R = 3h), the one the tests
/// instantiate (each variant costs a minute of compile time).
using tested_psm = planned_psm_t<psm_variant::bgk_seed>;

/// Aggregation time [s] of the resolved pair (PSM fluid Psm, central differences) under `plan`.
template <class Psm = tested_psm>
double resolved_pair_time(const scene_plan& plan) {
  if (std::is_same_v<Psm, tested_psm> && plan.collision != psm_variant::bgk_seed)
    throw std::logic_error("the pair tests instantiate the seed's pair on BGK; this plan chose another");
  auto s = make_planned_stepper<Psm>(plan, pair_particles(plan), pair_magnet(plan));
  return run_to_contact(s, plan.scene.radius, 4 * plan.steps);
}

/// Aggregation time [s] of the free-draining pair (overdamped, Stokes drag) under `plan`.
inline double free_draining_pair_time(const scene_plan& plan) {
  using stepper_t = coupled_stepper<no_lattice<2>, no_collision, hertz<double>, mutual_dipole<2>,
                                    overdamped<>, stokes_drag<>>;
  const periodic_box<2> box(Eigen::Vector2d::Zero(), Eigen::Vector2d(plan.scene.box[0], plan.scene.box[1]),
                            {true, true});
  const stokes_drag<> drag({plan.scene.viscosity});
  dem_system<2, hertz<double>, overdamped<>> dem(pair_particles(plan), box, planned_contact_law(plan),
                                                 overdamped<>(drag), planned_dem_params<double>(plan));
  stepper_t s(std::move(dem), pair_magnet(plan), drag, plan.time_step);
  return run_to_contact(s, plan.scene.radius, 4 * plan.steps);
}

/// Mutual dipoles with the seed's cutoff r_c = 4R, Gauss-Seidel to 1e-6 (falling back to the last
/// converged moments when a solve fails): the chain scenes' magnetism.
inline mutual_dipole<2> chain_magnet(const scene_plan& plan) {
  return mutual_dipole<2>({planned_magnetism<2>(plan), 4.0, 0.0, on_failure::fall_back},
                          gauss_seidel{{1e-6, 200}});
}

/// A small sheared suspension: one chain of 8 touching spheres spanning a 16R x 16R shear cell
/// (48h x 48h at the seed's R = 3h) along the field, the top plate moving at gamma_dot W, at Mason
/// number `mason` (2 t_m gamma_dot), sheared to strain 3. The lattice spacing (the resolution) is
/// the scene's to change; the cell stays 16R.
inline physical_scene sheared_chain_scene(double mason) {
  physical_scene s;
  s.particles = 8;
  s.box = {16 * s.radius, 16 * s.radius, 0};
  s.shear_rate = 2 * mason / s.magnetic_time();
  s.duration = 3;
  s.duration_in = duration_unit::strain;
  s.typical_separation = 2 * s.radius;
  return s;
}

/// The sheared chain's observable: the plate's shear stress (fluid + contacts) averaged over strain
/// `from`-`until` (default 1-3), in units of mu_f beta^2 H0^2 (mutual dipoles r_c = 4R, the seed's
/// PSM pair on BGK).
inline double sheared_chain_stress(const scene_plan& plan, double from = 1.0, double until = 3.0) {
  if (plan.collision != psm_variant::bgk_seed)
    throw std::logic_error("the sheared chain instantiates the seed's pair on BGK; this plan chose another");
  const double R = plan.scene.radius;
  particle_set<2> p;
  for (int k = 0; k < 8; ++k)
    p.add(Eigen::Vector2d(0.5 * plan.scene.box[0], R + 2 * R * k), R, plan.particle_density);
  auto s = make_planned_stepper<tested_psm>(plan, std::move(p), chain_magnet(plan));
  const double gd = plan.scene.shear_rate;
  double sum = 0;
  std::size_t n = 0;
  while (s.time() * gd < until) {
    s.step();
    if (s.time() * gd >= from) {
      sum += plate_shear_stress(s).total();
      ++n;
    }
  }
  const auto& sc = plan.scene;
  return sum / static_cast<double>(n) / magnetic_stress(sc.mu_f, sc.beta(), sc.field);
}

}  // namespace mrfluid::test
