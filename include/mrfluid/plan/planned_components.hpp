// What a run takes from a scene_plan: the parameters of each component, built from the plan in one
// place so that examples and tests do not re-derive them (docs/planning.md).
//
//   planned_magnetism<Dim>(plan)     mu_f, mu_p = mu_r mu_f, H0 along the last axis
//   planned_contact_law<Real>(plan)  Hertz with the softened modulus and the particles' nu
//   planned_dem_params<Real>(plan)   the overlap the DEM step was planned for, blow-up limits
//   planned_fluid_params<Dim>(plan)  the lattice extent, tau, walls and moving plate (shear)
//   with_planned_collision(plan, f)  calls f(std::type_identity<Psm>{}) with the planned PSM type
//
// Particles are added with plan.particle_density (the simulated, mass-scaled density) and the
// physical radius; positions, forces, stresses and times are in the real system's SI units.
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "mrfluid/dem/contact/hertz.hpp"
#include "mrfluid/dem/dem_system.hpp"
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

template <class Real = double>
[[nodiscard]] dem_params<Real> planned_dem_params(const scene_plan& plan) {
  dem_params<Real> d;
  d.characteristic_overlap = static_cast<Real>(plan.bounds.overlap);  // the overlap the step was planned for
  d.max_overlap = Real(0.2);  // 20 x the planned overlap: a blow-up, not a soft contact
  d.skin_fraction = Real(0.5);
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

/// Calls f(std::type_identity<P>{}) with P the planned PSM collision type; returns what f returns.
template <class F>
decltype(auto) with_planned_collision(const scene_plan& plan, F&& f) {
  namespace W = psm_weighting;
  namespace S = psm_solid;
  switch (plan.collision) {
    case psm_variant::bgk_seed:
      return f(std::type_identity<psm<bgk, W::noble_torczynski, S::noble_torczynski>>{});
    case psm_variant::bgk_superposition:
      return f(std::type_identity<psm<bgk, W::noble_torczynski, S::superposition>>{});
    case psm_variant::trt_seed:
      return f(std::type_identity<psm<trt, W::noble_torczynski, S::noble_torczynski>>{});
    case psm_variant::trt_superposition:
      break;
  }
  return f(std::type_identity<psm<trt, W::noble_torczynski, S::superposition>>{});
}

}  // namespace mrfluid
