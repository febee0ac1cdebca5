// The magnetic model a plan names (plan.magnetic), built in one place for the drivers:
//
//   fixed             fixed_dipole                       (seed Eqs. 2.19-2.20)
//   mutual            mutual_dipole + Gauss-Seidel        (seed Eqs. 2.21-2.24, its tolerance 1e-5)
//   tabulated         cutoff_tabulated, fixed moments     (exact two-sphere near field, docs/two_sphere.md)
//   tabulated-mutual  cutoff_tabulated, mutual moments
//
//   planned_magnet_options m;
//   m.table_file = "two_sphere_table_mu2000.txt";           // the tabulated models' cache
//   with_planned_magnet<2>(plan, m, [&](auto magnet) { run(std::move(magnet)); });
//
// The tabulated models hold their contact attraction at plan.scene.closest_gap
// (cutoff_tabulated::params::contact_gap): the planner sizes the contact and the step for the exact
// force at that gap (closest_gap = 0: the touching force, docs/two_sphere.md).
//
// The two-sphere table is the slow part (built once per mu_r; docs/two_sphere.md gives the
// time): cached_two_sphere_table reads it from the cache file when that file is for the scene's
// mu_r and reaches the table cutoff, and otherwise builds it and saves it there.
#pragma once

#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <ostream>
#include <string>
#include <utility>

#include "mrfluid/magnetic/cutoff_tabulated.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/gauss_seidel.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/plan/planned_components.hpp"
#include "mrfluid/plan/scene_planner.hpp"

namespace mrfluid {

struct planned_magnet_options {
  double cutoff_radii = 4.0;        ///< r_c / R: the magnetic interaction range (the seed's 4R)
  double table_cutoff_radii = 4.0;  ///< r_t / R: the tabulated models' exact near field
  std::string table_file;           ///< the two-sphere table's cache file ("": build, do not save)
  double tolerance = 1e-5;          ///< Gauss-Seidel relative tolerance (the seed's)
  int max_iterations = 200;         ///< Gauss-Seidel sweeps before the fall-back
  double switch_start = 1.0;        ///< fixed, mutual: smooth switch from switch_start r_c (1: sharp)
  int predictor_order = 0;          ///< mutual: the warm start's extrapolation order (0: last moments)
};

/// The two-sphere table for mu_r reaching d = table_cutoff a: read from `path` when it is there
/// and fits, otherwise built (and saved to `path` unless it is empty). What happened is written
/// to `log` (a line) when given; a cache file that cannot be read is reported and rebuilt.
[[nodiscard]] inline two_sphere_table cached_two_sphere_table(const std::string& path, double mu_r,
                                                              double table_cutoff,
                                                              std::ostream* log = nullptr) {
  if (!path.empty() && std::filesystem::exists(path)) {
    try {
      two_sphere_table t = two_sphere_table::load(path);
      if (std::abs(t.mu_r() - mu_r) <= 1e-9 * mu_r && t.max_distance() >= table_cutoff * (1 - 1e-12)) {
        if (log) *log << "  two-sphere table read from " << path << '\n';
        return t;
      }
      if (log)
        *log << "  " << path << " is for mu_r = " << t.mu_r() << " up to d = " << t.max_distance()
             << " a; rebuilding\n";
    } catch (const std::exception& e) {
      if (log) *log << "  " << path << ": " << e.what() << "; rebuilding\n";
    }
  }
  two_sphere_table_params tp;
  tp.table_cutoff = table_cutoff;
  const auto t0 = std::chrono::steady_clock::now();
  two_sphere_table t = two_sphere_table::build(mu_r, tp);
  if (log)
    *log << "  two-sphere table built in "
         << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
  if (!path.empty()) {
    t.save(path);
    if (log) *log << ", saved to " << path;
  }
  if (log) *log << '\n';
  return t;
}

/// Calls f(model) with the magnetic model plan.magnetic names (header comment), built for the
/// plan's field and permeabilities; returns what f returns.
template <int Dim, class F>
decltype(auto) with_planned_magnet(const scene_plan& plan, const planned_magnet_options& o, F&& f,
                                   std::ostream* log = nullptr) {
  require(std::isfinite(o.cutoff_radii) && o.cutoff_radii > 2, "cutoff_radii", o.cutoff_radii,
          "must exceed 2 (touching spheres) [radii]");
  const auto mp = planned_magnetism<Dim>(plan);
  switch (plan.magnetic) {
    case magnetic_choice::fixed: {
      typename fixed_dipole<Dim>::params fp{{mp, o.cutoff_radii, 0.0}};
      fp.switch_start = o.switch_start;
      return f(fixed_dipole<Dim>(fp));
    }
    case magnetic_choice::mutual: {
      typename mutual_dipole<Dim>::params mp_{{mp, o.cutoff_radii, 0.0}, on_failure::fall_back};
      mp_.switch_start = o.switch_start;
      mp_.predictor_order = o.predictor_order;
      return f(mutual_dipole<Dim>(mp_, gauss_seidel{{o.tolerance, o.max_iterations}}));
    }
    case magnetic_choice::tabulated:
    case magnetic_choice::tabulated_mutual: {
      require(o.switch_start == 1.0, "switch_start", o.switch_start,
              "the tabulated models cut off sharply: leave it at 1 or choose the fixed or mutual model");
      two_sphere_table table =
          cached_two_sphere_table(o.table_file, plan.scene.permeability_ratio, o.table_cutoff_radii, log);
      if (plan.magnetic == magnetic_choice::tabulated) {
        typename cutoff_tabulated<Dim>::params tp;
        tp.magnetic = mp;
        tp.cutoff_radii = o.cutoff_radii;
        tp.table_cutoff_radii = o.table_cutoff_radii;
        tp.contact_gap = plan.scene.closest_gap;
        return f(cutoff_tabulated<Dim>(tp, std::move(table)));
      }
      using mutual_tabulated = cutoff_tabulated<Dim, double, mutual_moments<>>;
      typename mutual_tabulated::params tp;
      tp.magnetic = mp;
      tp.cutoff_radii = o.cutoff_radii;
      tp.table_cutoff_radii = o.table_cutoff_radii;
      tp.contact_gap = plan.scene.closest_gap;
      tp.failure = on_failure::fall_back;
      return f(mutual_tabulated(tp, std::move(table)));
    }
    case magnetic_choice::automatic:
      break;
  }
  throw invalid_parameter("plan.magnetic",
                          "mrfluid: the plan has no magnetic model (automatic was not resolved)");
}

}  // namespace mrfluid
