// The planned resolved scene over MPI ranks: plan/planned_stepper.hpp's make_planned_stepper with a
// distributed_coupled_stepper (mpi/distributed_coupled_stepper.hpp) in place of coupled_stepper.
// The same planned components (box, Hertz contacts with the softened modulus, rigid plates, DEM
// parameters, lattice, central differences, the planned DEM sub-step, the Couette start); the
// blocks stream two-lattice. Needs <mpi.h>: link mrfluid::mpi.
//
//   auto s = make_planned_distributed_stepper<Psm>(MPI_COMM_WORLD, plan, particles, magnet);
//   while (s->time() * gamma_dot < strain) s->step();
//
// Refused (invalid_parameter, on every rank: the plan is the same) where the decomposition has no
// counterpart yet: friction, and a shear cell's magnetism across the plates
// (magnetism_across_plates = walls is needed).
#pragma once

#include <mpi.h>

#include <memory>
#include <type_traits>
#include <utility>

#include "mrfluid/dem/contact/hertz.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/lattice/D2Q9.hpp"
#include "mrfluid/lattice/D3Q19.hpp"
#include "mrfluid/mpi/distributed_coupled_stepper.hpp"
#include "mrfluid/plan/planned_components.hpp"
#include "mrfluid/plan/planned_stepper.hpp"

namespace mrfluid {

/// The distributed stepper type of a planned resolved scene in Dim dimensions.
template <int Dim, class Psm, class Magnet>
using planned_distributed_stepper_t =
    distributed_coupled_stepper<std::conditional_t<Dim == 2, D2Q9, D3Q19>, Psm, hertz<double>, Magnet>;

/// Collective: builds the planned resolved scene with these particles and this magnetic model
/// over the ranks of `comm` (every rank passes the same plan, particles and model).
template <class Psm, int Dim, class Magnet>
[[nodiscard]] std::unique_ptr<planned_distributed_stepper_t<Dim, Psm, Magnet>>
make_planned_distributed_stepper(MPI_Comm comm, const scene_plan& plan,
                                 const particle_set<Dim, double>& particles, Magnet magnet) {
  require_frictionless(plan, "make_planned_distributed_stepper");
  const bool shear = plan.scene.shear_rate > 0;
  if (shear && plan.magnetism_across_plates)
    throw_invalid(
        "magnetism_across_plates", "periodic",
        "is not decomposed over ranks yet: a shear cell over MPI ranks needs magnetism_across_plates "
        "= walls (docs/parallel.md, \"Not yet\")");
  using stepper_t = planned_distributed_stepper_t<Dim, Psm, Magnet>;
  // the planned DEM step is dt / n_s exactly; the margin keeps n_s from rounding up
  auto s = std::make_unique<stepper_t>(comm, planned_fluid_params<Dim>(plan), Psm{}, plan.units(), particles,
                                       planned_box<Dim>(plan), planned_pair_law<hertz<double>>(plan),
                                       planned_plate_law<hertz<double>>(plan), planned_walls<Dim>(plan),
                                       std::move(magnet), central_difference{},
                                       planned_dem_params<double>(plan), plan.dem_time_step * (1 + 1e-12));
  if (shear && plan.start_fluid == fluid_start::couette) start_in_couette_profile(s->fluid());
  return s;
}

}  // namespace mrfluid
