// What a run takes from a scene_plan: the parameters of each component, built from the plan in one
// place so that examples and tests do not re-derive them (docs/planning.md).
//
//   planned_magnetism<Dim>(plan)     mu_f, mu_p = mu_r mu_f, H0 along the last axis
//   planned_contact_law<Real>(plan)  Hertz with the softened modulus and the particles' nu
//   with_planned_contact_law(plan, f)  calls f(std::type_identity<Law>{}) with hertz<double>, or
//                                    planned_frictional_law_t<double> for a scene with friction
//   planned_pair_law<Law>(plan), planned_plate_law<Law>(plan)  that law between particles, and
//                                    against a rigid plate
//   planned_dem_params<Real>(plan)   the overlap the DEM step was planned for, blow-up limits
//   planned_fluid_params<Dim>(plan)  the lattice extent, tau, walls and moving plate (shear)
//   with_planned_collision(plan, f)  calls f(std::type_identity<Psm>{}) with the planned PSM type
//                                    (the seed's operator on BGK or TRT: the ones for free particles)
//   planned_box<Dim>(plan)           the scene's box: periodic, or walls across the last axis (shear)
//   planned_walls<Dim>(plan)         (shear) the fixed bottom plate and the top plate moving at v0
//   random_planned_particles<Dim>(plan, seed)  N non-overlapping spheres, uniformly random
//   spanning_planned_chains<Dim>(plan, chains)  a chained start: straight chains across the gap
//
// Particles are added with plan.particle_density (the simulated, mass-scaled density) and the
// physical radius; positions, forces, stresses and times are in the real system's SI units.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/dem/contact/frictional.hpp"
#include "mrfluid/dem/contact/hertz.hpp"
#include "mrfluid/dem/dem_system.hpp"
#include "mrfluid/dem/walls.hpp"
#include "mrfluid/lbm/fluid.hpp"
#include "mrfluid/lbm/psm.hpp"
#include "mrfluid/lbm/trt.hpp"
#include "mrfluid/magnetic/magnetic_properties.hpp"
#include "mrfluid/plan/scene_planner.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
[[nodiscard]] magnetic_properties<Dim, Real> planned_magnetism(const scene_plan& plan) {
  require(plan.scene.dimension == Dim, "plan.scene.dimension", plan.scene.dimension,
          "differs from the component's dimension " + std::to_string(Dim));
  magnetic_properties<Dim, Real> mp;
  mp.mu_f = static_cast<Real>(plan.scene.mu_f);
  mp.mu_p = static_cast<Real>(plan.scene.permeability_ratio * plan.scene.mu_f);
  mp.H0 = Eigen::Matrix<Real, Dim, 1>::Zero();
  mp.H0[Dim - 1] = static_cast<Real>(plan.scene.field);
  return mp;
}

template <class Real = double>
[[nodiscard]] hertz<Real> planned_contact_law(const scene_plan& plan) {
  return hertz<Real>({static_cast<Real>(plan.youngs_modulus), static_cast<Real>(plan.scene.poisson_ratio)});
}

/// The same particles against a rigid wall (shear cells).
template <class Real = double>
[[nodiscard]] hertz<Real> planned_wall_law(const scene_plan& plan) {
  const auto nu = static_cast<Real>(plan.scene.poisson_ratio);
  return hertz<Real>({static_cast<Real>(plan.youngs_modulus), nu},
                     {std::numeric_limits<Real>::infinity(), nu});
}

/// The contact law of a plan with friction: Hertz-Mindlin with the softened modulus (the tangential
/// stiffness keeps its ratio to the normal one), the scene's μ, and elastic-plastic rolling
/// resistance with its μ_r (none when 0); no dashpots (the fluid damps, as in the seed).
template <class Real = double>
using planned_frictional_law_t =
    frictional<hertz<Real>, mindlin_tangential<Real>, elastic_plastic_rolling<Real>>;

/// The plan's law of type Law (hertz<Real> or planned_frictional_law_t<Real>) between two particles.
template <class Law>
[[nodiscard]] Law planned_pair_law(const scene_plan& plan) {
  using Real = typename Law::real;
  if constexpr (std::is_same_v<Law, hertz<Real>>) {
    return planned_contact_law<Real>(plan);
  } else {
    static_assert(std::is_same_v<Law, planned_frictional_law_t<Real>>,
                  "planned_pair_law: hertz or the frictional law");
    const auto E = static_cast<Real>(plan.youngs_modulus), nu = static_cast<Real>(plan.scene.poisson_ratio);
    return Law(planned_contact_law<Real>(plan),
               mindlin_tangential<Real>({E, nu, static_cast<Real>(plan.scene.friction)}),
               elastic_plastic_rolling<Real>({static_cast<Real>(plan.scene.rolling_friction)}));
  }
}

/// The same against a rigid plate.
template <class Law>
[[nodiscard]] Law planned_plate_law(const scene_plan& plan) {
  using Real = typename Law::real;
  if constexpr (std::is_same_v<Law, hertz<Real>>) {
    return planned_wall_law<Real>(plan);
  } else {
    static_assert(std::is_same_v<Law, planned_frictional_law_t<Real>>,
                  "planned_plate_law: hertz or the frictional law");
    const auto E = static_cast<Real>(plan.youngs_modulus), nu = static_cast<Real>(plan.scene.poisson_ratio);
    const auto mu = static_cast<Real>(plan.scene.friction), rigid = std::numeric_limits<Real>::infinity();
    return Law(planned_wall_law<Real>(plan), mindlin_tangential<Real>({E, nu, mu}, {rigid, nu, mu}),
               elastic_plastic_rolling<Real>({static_cast<Real>(plan.scene.rolling_friction)}));
  }
}

/// Calls f(std::type_identity<Law>{}) with the plan's contact law type: hertz<double>, or
/// planned_frictional_law_t<double> when the scene has friction or rolling friction.
template <class F>
decltype(auto) with_planned_contact_law(const scene_plan& plan, F&& f) {
  if (plan.scene.frictional()) return f(std::type_identity<planned_frictional_law_t<double>>{});
  return f(std::type_identity<hertz<double>>{});
}

/// Refuses a frictional plan where a frictionless law was built (an example or driver that has not
/// gone through with_planned_contact_law would otherwise drop the friction silently).
inline void require_frictionless(const scene_plan& plan, const char* who) {
  require(!plan.scene.frictional(), "scene.friction", plan.scene.friction,
          std::string(who) +
              " builds frictionless (Hertz) contacts: a scene with friction or rolling_friction "
              "needs the frictional law (with_planned_contact_law)");
}

template <class Real = double>
[[nodiscard]] dem_params<Real> planned_dem_params(const scene_plan& plan) {
  dem_params<Real> d;
  d.characteristic_overlap = static_cast<Real>(plan.bounds.overlap);  // the overlap the step was planned for
  d.max_overlap = Real(0.2);  // 20 x the planned overlap: a blow-up, not a soft contact
  d.skin_fraction = Real(0.5);
  // the blow-up check's energy floor: every particle at the expected speed U_p (a scene that starts
  // at rest has no initial energy to compare with)
  const double R = plan.scene.radius;
  const double m = plan.particle_density * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  d.energy_scale = static_cast<Real>(0.5 * m * plan.particle_speed * plan.particle_speed *
                                     static_cast<double>(plan.scene.particles));
  // the overdamped step 0.15 gamma / k is not an inertial one (Eq. 2.10 does not apply)
  d.allow_above_critical_time_step = !plan.resolved();
  return d;
}

/// Lattice parameters of the plan: periodic, or (shear) walls across the last axis with the top
/// plate moving along the first at v0 = gamma_dot W.
template <int Dim, class Real = double>
[[nodiscard]] fluid_params<Dim, Real> planned_fluid_params(const scene_plan& plan) {
  require(plan.resolved(), "plan.hydrodynamics", to_string(plan.hydrodynamics), "has no fluid lattice");
  require(plan.scene.dimension == Dim, "plan.scene.dimension", plan.scene.dimension,
          "differs from the lattice's dimension " + std::to_string(Dim));
  fluid_params<Dim, Real> f;
  for (int a = 0; a < Dim; ++a) f.extent[static_cast<std::size_t>(a)] = plan.extent(a);
  f.tau = static_cast<Real>(plan.tau);
  if (plan.scene.shear_rate > 0) {
    auto& b = f.boundary[Dim - 1];
    b.walls = true;
    b.upper_velocity[0] =
        static_cast<Real>(plan.units().velocity_to_lattice(plan.scene.shear_rate * plan.scene.gap()));
  }
  return f;
}

/// The scene's box from the origin: periodic on every axis, except across the last one in a
/// shear cell (the plates).
template <int Dim, class Real = double>
[[nodiscard]] periodic_box<Dim, Real> planned_box(const scene_plan& plan) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  vector upper;
  std::array<bool, Dim> periodic{};
  for (int a = 0; a < Dim; ++a) {
    upper[a] = static_cast<Real>(plan.scene.box[static_cast<std::size_t>(a)]);
    periodic[static_cast<std::size_t>(a)] = !(plan.scene.shear_rate > 0 && a == Dim - 1);
  }
  return periodic_box<Dim, Real>(vector::Zero(), upper, periodic);
}

/// The plates of a shear cell: the bottom one at rest, the top one moving along the first axis at
/// v0 = gamma_dot W; none without shear.
template <int Dim, class Real = double>
[[nodiscard]] std::vector<flat_wall<Dim, Real>> planned_walls(const scene_plan& plan) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  if (!(plan.scene.shear_rate > 0)) return {};
  const vector up = vector::Unit(Dim - 1);
  const vector top = static_cast<Real>(plan.scene.gap()) * up;
  const vector v0 = static_cast<Real>(plan.scene.shear_rate * plan.scene.gap()) * vector::Unit(0);
  return {flat_wall<Dim, Real>::make(vector::Zero(), up), flat_wall<Dim, Real>::make(top, -up, v0)};
}

/// plan.scene.particles spheres of the scene's radius and the plan's (simulated) density at
/// uniformly random positions, no two closer than 2.02 R and (shear) none within 1.05 R of a
/// plate; seeded, so a run can be repeated. Refuses a fraction it cannot place in 1000 N tries.
template <int Dim, class Real = double>
[[nodiscard]] particle_set<Dim, Real> random_planned_particles(const scene_plan& plan, std::uint64_t seed) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  const auto box = planned_box<Dim, Real>(plan);
  const auto R = static_cast<Real>(plan.scene.radius);
  const bool plates = plan.scene.shear_rate > 0;
  std::mt19937_64 rng(seed);
  particle_set<Dim, Real> p;
  p.reserve(plan.scene.particles);
  std::vector<vector> placed;
  std::size_t tries = 0;
  while (p.size() < plan.scene.particles) {
    require(++tries < 1000 * plan.scene.particles + 1000, "scene.particles", plan.scene.particles,
            "could not be placed without overlap (the fraction is too high for random placement)");
    vector x;
    for (int a = 0; a < Dim; ++a) {
      const Real L = box.length()[a];
      const Real margin = plates && a == Dim - 1 ? Real(1.05) * R : Real(0);
      x[a] = margin + std::uniform_real_distribution<Real>(0, L - 2 * margin)(rng);
    }
    bool ok = true;
    for (const auto& y : placed) {
      if (box.minimum_image(y, x).norm() < Real(2.02) * R) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    placed.push_back(x);
    p.add(x, R, static_cast<Real>(plan.particle_density));
  }
  return p;
}

/// Spheres that fit in one straight chain of touching spheres across the last axis (the gap of a
/// shear cell, or the periodic height).
[[nodiscard]] inline std::size_t particles_per_spanning_chain(const physical_scene& scene) {
  return static_cast<std::size_t>(std::floor(scene.box[static_cast<std::size_t>(scene.dimension - 1)] /
                                             (2 * scene.radius) * (1 + 1e-12)));
}

/// A chained start: `chains` straight chains of touching spheres along the field (the last axis),
/// each spanning the box (a shear cell: from plate to plate), evenly spaced along the first axis
/// (3D: in a square arrangement over the first two). plan.scene.particles must be chains x
/// particles_per_spanning_chain(plan.scene): the planner sized the scene for that many.
template <int Dim, class Real = double>
[[nodiscard]] particle_set<Dim, Real> spanning_planned_chains(const scene_plan& plan, std::size_t chains) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  const std::size_t n = particles_per_spanning_chain(plan.scene);
  require(chains > 0 && n > 0, "chains", chains, "must be at least one chain of at least one sphere");
  require(plan.scene.particles == chains * n, "scene.particles", plan.scene.particles,
          "must be chains x spheres per chain = " + std::to_string(chains) + " x " + std::to_string(n) +
              " = " + std::to_string(chains * n));
  const auto R = static_cast<Real>(plan.scene.radius);
  const auto L = static_cast<Real>(plan.scene.box[static_cast<std::size_t>(Dim - 1)]);
  const Real first = (L - 2 * R * static_cast<Real>(n)) / 2 + R;  // centred across the gap
  std::size_t per_row = chains;
  if constexpr (Dim == 3)
    per_row = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(chains))));
  const std::size_t rows = (chains + per_row - 1) / per_row;
  particle_set<Dim, Real> p;
  p.reserve(chains * n);
  for (std::size_t c = 0; c < chains; ++c) {
    vector x = vector::Zero();
    x[0] = static_cast<Real>(plan.scene.box[0]) * (static_cast<Real>(c % per_row) + Real(0.5)) /
           static_cast<Real>(per_row);
    if constexpr (Dim == 3)
      x[1] = static_cast<Real>(plan.scene.box[1]) * (static_cast<Real>(c / per_row) + Real(0.5)) /
             static_cast<Real>(rows);
    for (std::size_t k = 0; k < n; ++k) {
      x[Dim - 1] = first + 2 * R * static_cast<Real>(k);
      p.add(x, R, static_cast<Real>(plan.particle_density));
    }
  }
  (void)rows;
  return p;
}

/// The PSM type of a psm_variant that free particles can use (the seed's solid operator).
template <psm_variant V>
using planned_psm_t = psm<std::conditional_t<uses_trt(V), trt, bgk>, psm_weighting::noble_torczynski,
                          psm_solid::noble_torczynski>;

/// Calls f(std::type_identity<P>{}) with P the planned PSM collision type; returns what f returns.
/// Only the seed's solid operator is instantiated (on BGK and TRT): the superposition operator is
/// unstable for free particles (docs/coupling.md), so a plan naming it is refused here; a scene of
/// fixed particles names psm<..., psm_solid::superposition> itself.
template <class F>
decltype(auto) with_planned_collision(const scene_plan& plan, F&& f) {
  require(plan.collision == psm_variant::bgk_seed || plan.collision == psm_variant::trt_seed,
          "plan.collision", to_string(plan.collision),
          "is unstable for freely moving particles (docs/coupling.md)");
  if (plan.collision == psm_variant::trt_seed)
    return f(std::type_identity<planned_psm_t<psm_variant::trt_seed>>{});
  return f(std::type_identity<planned_psm_t<psm_variant::bgk_seed>>{});
}

}  // namespace mrfluid
