// mrfluid::distributed_coupled_stepper: coupled_stepper's resolved scene (a PSM fluid and its
// particles, optionally magnetic) over MPI ranks (issue 19). Needs <mpi.h>: link mrfluid::mpi.
//
//   distributed_coupled_stepper<D2Q9, psm_t, hertz<double>, fixed_dipole<2>> s(
//       MPI_COMM_WORLD, fluid_params, psm_t{}, units, particles, box, pair_law, wall_law, walls,
//       magnetic, central_difference{}, dem_params, max_dem_dt);
//   s.run(1000);
//
// Every rank passes the same whole scene, as to the serial coupled_stepper (the same fluid params,
// unit converter, particles, box, laws, walls, magnetic model). The components:
//   fluid     distributed_fluid: the lattice in blocks (block_split, or the rank grid given)
//   dem       distributed_dem over the same blocks (block_cells: the lattice nodes, h wide), so a
//             rank owns the particles whose centre lies among the nodes it steps, and holds as
//             ghosts every particle that reaches them (the ghost range 2 R_max + skin exceeds the
//             PSM reach R_max + skin / 2 of a particle that moved up to half the skin since the
//             last rebuild)
//   exchange  psm_exchange of the rank's block: the coverage map of the block's nodes from the
//             owned and ghost particles, and the loads summed per local particle
// and step() is coupled_stepper's schedule:
//
//   for each of the n_s DEM sub-steps of dt / n_s:
//     dem.step's drift, ghosts forwarded (positions, velocities, angular velocities) or a rebuild,
//       contact and magnetic forces, then
//       on the first sub-step, the fluid:
//         map       every local particle into the block's coverage map; the fastest particle of
//                   all ranks checked against the lattice sound speed (every rank throws the same)
//         fluid     PSM collide + stream, halo exchange
//         loads     summed per local particle over the block's nodes; each ghost's part added into
//                   its owner's (distributed_dem::reverse_add), carried by the particle until the
//                   next fluid step (a rebuild between sub-steps moves it with its particle)
//       the held loads added (SI), then the integrator's second half and the checks.
//
// Same bits? On one rank, the serial coupled_stepper's (two-lattice streaming) bit for bit: the same
// map, the same sweep per node (lattice_fluid's split rows: plain stretches and covered runs), the
// same per-band load sums. On more ranks the fluid and the contacts are computed as in the serial
// run, but a particle that reaches over a block face has its load summed in two parts (each rank's
// band sums over its own nodes, then the owner's part plus the others' in neighbour order) instead of
// the serial per-band order over the whole lattice, and a particle seen across a cut periodic edge
// is mapped from its shifted image (the same cells, the offsets rounded from other operands). So the
// loads agree with the serial run to round-off, and the trajectories to round-off grown by the
// dynamics; tests/unit/mpi/test_distributed_coupled.cpp bounds both. Mass is conserved exactly and
// momentum (fluid plus particles) to round-off on any rank count.
//
// Checkpoints: the two components' own, written in parallel (each rank its fluid block and its
// particles, rank 0 the two indices), restartable on any rank count; on the same rank count the
// run goes on bit for bit.
//
// Not yet: the AA in-place streaming across ranks (the fluid blocks stream two-lattice), the fully
// periodic magnetism of a shear cell (coupled_stepper::set_magnetism_fully_periodic), Gauss-Seidel
// moments (distributed_dem's models: fixed, tabulated with fixed moments, mutual by Jacobi or CG).
#pragma once

#include <mpi.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/units.hpp"
#include "mrfluid/coupling/hydrodynamic_force.hpp"
#include "mrfluid/coupling/psm_exchange.hpp"
#include "mrfluid/coupling/scene_policies.hpp"
#include "mrfluid/coupling/subcycling.hpp"
#include "mrfluid/io/checkpoint.hpp"
#include "mrfluid/lbm/psm.hpp"
#include "mrfluid/mpi/collective.hpp"
#include "mrfluid/mpi/distributed_dem.hpp"
#include "mrfluid/mpi/distributed_fluid.hpp"

namespace mrfluid {

template <class LatticeT, class Collision, ContactLaw Contact, class Magnetic = no_magnetism,
          class Integ = central_difference, class Real = double>
class distributed_coupled_stepper {
 public:
  static constexpr int dimension = LatticeT::d;
  static constexpr bool resolved = true;  ///< as coupled_stepper's (observe/wall_stress.hpp asks)
  static_assert(detail::is_psm_v<Collision>,
                "mrfluid::distributed_coupled_stepper: the resolved coupling needs a psm<...> collision");
  static_assert(std::is_same_v<typename Contact::real, Real>,
                "mrfluid::distributed_coupled_stepper: the contact law's real type must be the fluid's");
  using fluid_type = distributed_fluid<LatticeT, Collision, Real>;
  using dem_type = distributed_dem<dimension, Contact, Integ, Magnetic>;
  using exchange_type = psm_exchange<dimension, Real>;
  using particles_type = particle_set<dimension, Real>;
  using box_type = periodic_box<dimension, Real>;
  using wall_type = flat_wall<dimension, Real>;
  using coordinates = typename fluid_type::coordinates;

  /// Collective. The fluid's params and collision, the unit converter, and the particle scene as
  /// for coupled_stepper(fluid, units, dem_system(all, box, pair_law, wall_law, walls, integrator,
  /// dem_params), magnetic, max_dem_dt); ranks: the rank grid, or all zero for block_split::best.
  distributed_coupled_stepper(MPI_Comm comm, const typename fluid_type::params& fluid_params,
                              Collision collision, const unit_converter& units, const particles_type& all,
                              const box_type& box, const Contact& pair_law, const Contact& wall_law,
                              std::vector<wall_type> walls, Magnetic magnetic, Integ integrator,
                              const dem_params<Real>& dem_prm, Real max_dem_dt, const coordinates& ranks = {})
      : units_(units),
        fluid_(comm, fluid_params, std::move(collision), ranks),
        dem_(comm, all, box, pair_law, wall_law, std::move(walls), std::move(magnetic), std::move(integrator),
             dem_prm, blocks_of(fluid_, units)),
        exchange_(fluid_, units, box, 0, block_of(fluid_)),
        substeps_(subcycle_count(units.time_step(), static_cast<double>(max_dem_dt))),
        dem_dt_(static_cast<Real>(units.time_step() / substeps_)),
        step_dt_(static_cast<Real>(units.time_step())) {
    check_cut_periodic_axes(units);
    dem_.carry_loads();
  }
  distributed_coupled_stepper(const distributed_coupled_stepper&) = delete;
  distributed_coupled_stepper& operator=(const distributed_coupled_stepper&) = delete;

  /// Collective: one fluid step and its n_s DEM sub-steps (the file comment's schedule).
  void step() {
    for (int s = 0; s < substeps_; ++s) {
      dem_.step(dem_dt_, [&](particles_type& p) {
        if (s == 0) fluid_step(p);
        add_hydrodynamic_loads(dem_.held_loads(), units_, p);
      });
    }
    ++steps_;
  }
  void run(std::size_t steps) {
    for (std::size_t k = 0; k < steps; ++k) step();
  }

  // ---- checkpoints (collective) -----------------------------------------------------------------
  /// Writes the fluid's blocks and index ("<path>.fluid", distributed_fluid::save) and the
  /// particles' parts and index ("<path>.dem", distributed_dem::save): each rank its own. The loads
  /// held over a step's sub-steps are not needed: a step starts with a fluid step.
  void save(const std::filesystem::path& path) const {
    fluid_.save(part(path, ".fluid"));
    dem_.save(part(path, ".dem"));
  }
  /// Restores save()'s files on any rank count. The two parts' steps are checked against each other
  /// first (both files read whole, checksums included): parts of different saves are refused on
  /// every rank and the stepper is left unchanged. Each part then checks its own set-up (extent,
  /// particle count) before it changes anything; a particle part refused there after the fluid's
  /// was restored leaves a stepper to be loaded again or discarded.
  void load(const std::filesystem::path& path) {
    std::exception_ptr error;
    try {
      const auto fluid_steps =
          checkpoint_reader(part(path, ".fluid")).template scalar<std::uint64_t>("steps");
      const auto dem_steps = checkpoint_reader(part(path, ".dem")).template scalar<std::uint64_t>("steps");
      const std::uint64_t expected = fluid_steps * std::uint64_t(substeps_);
      require(dem_steps == expected, "checkpoint dem steps", dem_steps,
              "must be the fluid's steps times the sub-steps (" + std::to_string(expected) +
                  "): the two parts come from different saves");
    } catch (...) {
      error = std::current_exception();
    }
    detail::agree_or_throw(fluid_.communicator(), error, "distributed_coupled_stepper", "load");
    fluid_.load(part(path, ".fluid"));
    dem_.load(part(path, ".dem"));
    steps_ = fluid_.steps_done();
  }

  // ---- access -----------------------------------------------------------------------------------
  [[nodiscard]] std::size_t steps() const noexcept { return steps_; }
  /// Physical time [s].
  [[nodiscard]] double time() const noexcept { return double(steps_) * double(step_dt_); }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  [[nodiscard]] Real dem_time_step() const noexcept { return dem_dt_; }
  [[nodiscard]] Real time_step() const noexcept { return step_dt_; }
  [[nodiscard]] const fluid_type& fluid() const noexcept { return fluid_; }
  /// The fluid, e.g. to set its start (collective calls only: distributed_fluid::initialize).
  [[nodiscard]] fluid_type& fluid() noexcept { return fluid_; }
  [[nodiscard]] const dem_type& dem() const noexcept { return dem_; }
  /// This rank's exchange: its block's coverage map and the local particles' loads of the last
  /// fluid step (lattice units, before the ghosts' parts were summed into their owners).
  [[nodiscard]] const exchange_type& exchange() const noexcept { return exchange_; }
  /// This rank's carried loads of the last fluid step (lattice units; complete on owned particles).
  [[nodiscard]] const hydrodynamic_loads<dimension, Real>& held_loads() const noexcept {
    return dem_.held_loads();
  }

 private:
  static lattice_block<dimension> block_of(const fluid_type& f) {
    lattice_block<dimension> b;
    for (std::size_t a = 0; a < std::size_t(dimension); ++a)
      b.extent[a] = f.local_extent()[a], b.offset[a] = f.local_offset()[a];
    return b;
  }
  static typename dem_type::block_cells blocks_of(const fluid_type& f, const unit_converter& units) {
    typename dem_type::block_cells c{f.split(), {}};
    c.width.fill(static_cast<Real>(units.lattice_spacing()));
    return c;
  }
  // Along a periodic axis cut into blocks, a particle is mapped at one image: the rest of the
  // lattice beyond a block must be wider than a particle (with a node to spare), or a particle
  // could cover both ends of the block.
  void check_cut_periodic_axes(const unit_converter& units) const {
    const auto& split = fluid_.split();
    const double diameter = 2 * double(dem_.max_radius()) / units.lattice_spacing() + 1;
    for (std::size_t a = 0; a < std::size_t(dimension); ++a) {
      if (fluid_.parameters().boundary[a].walls || split.ranks[a] == 1) continue;
      for (std::size_t c = 0; c < split.ranks[a]; ++c) {
        const double rest = double(split.global[a] - split.extent(a, c));
        require(rest >= diameter, "ranks along axis " + std::to_string(a), split.ranks[a],
                "leave " + detail::to_text(rest) +
                    " nodes beyond a block, fewer than a particle's 2 R / h + 1 = " +
                    detail::to_text(diameter) + ": use fewer ranks along this axis");
      }
    }
  }
  static std::filesystem::path part(const std::filesystem::path& path, const char* suffix) {
    return path.string() + suffix;
  }

  // The fluid step at the particles' current state (first sub-step, forces in).
  void fluid_step(const particles_type& p) {
    exchange_.to_lattice_units(p);
    check_speeds();
    exchange_.build_map();
    fluid_.step(exchange_.coverage());
    exchange_.collect_loads();
    auto& held = dem_.held_loads();
    held.force = exchange_.loads().force;
    held.torque = exchange_.loads().torque;
    dem_.reverse_add(held.force, held.torque);
  }

  // psm_exchange's speed check over all ranks: the fastest particle anywhere (ties: the lowest
  // global index, as the serial scan finds it; NaN counts as infinitely fast).
  void check_speeds() const {
    const auto [v2, local] = exchange_.fastest();
    const auto& id = dem_.global_indices();
    struct {
      double v2;
      int id;
    } mine{std::isnan(double(v2)) ? HUGE_VAL : double(v2), id.empty() ? 0 : int(id[local])}, worst{};
    detail::mpi_check(MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, fluid_.communicator()),
                      "MPI_Allreduce (particle speeds)");
    if (!exchange_type::speed_allowed(Real(worst.v2)))
      throw exchange_.speed_error(Real(worst.v2), std::size_t(worst.id), steps_);
  }

  coupling_units<dimension> units_;
  fluid_type fluid_;
  dem_type dem_;
  exchange_type exchange_;
  std::size_t steps_ = 0;
  int substeps_ = 1;
  Real dem_dt_ = 0, step_dt_ = 1;
};

}  // namespace mrfluid
