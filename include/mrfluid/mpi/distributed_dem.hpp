// mrfluid::distributed_dem: dem_system's contact DEM over MPI ranks (issue 19), with the serial
// system's bits on any rank count.
//
// Decomposition. The box is cut into blocks of whole search cells (cells of the contact range
// r = 2 R_max + skin, as many as fit along each axis), split over the ranks by block_split (the
// fewest cut cells' worth of face); ranks are numbered as MPI_Cart numbers them (last axis
// fastest). A rank owns the particles whose centre lies in its block at the last neighbour-list
// rebuild, and holds as ghosts every particle of another block closer than r to its block. Between
// rebuilds particles keep their owner (they move less than half the skin, so every contact of an
// owned particle is with a particle held); at a rebuild, which every rank takes together when
// any particle anywhere has moved more than half the skin (the serial Verlet test), owned
// particles that left the block migrate to their new owner with their whole state, and the ghosts
// are chosen afresh. Every step the owners send their ghosts' positions and velocities to the
// ranks holding them (non-blocking, neighbour ranks only: the blocks within r of this one).
//
// Why the bits are the serial ones. Positions stay in global coordinates and every displacement is
// the minimum image in the whole box, as in dem_system (no shifted image copies). A rank keeps
// its particles in global-index order and searches them on the whole set's cell grid
// (cell_list::set_grid_points), so its pair list is the serial Verlet list's pairs that touch an
// owned particle, in the serial order. Each pair with a ghost is evaluated on both ranks that hold
// one of its particles (no force is sent back: LAMMPS's `newton off`), so each owned particle's
// force is the serial sum, term by term in the serial order. The integrator acts per particle.
// The walls' forces are the touching particles' contributions gathered and summed in particle
// order (gather_wall_forces). Sums over ranks that are only checked (the kinetic energy against
// the blow-up limit, the potential energy of the reference) are reduced in another order.
//
// Magnetism (a Magnetic model: coupled_stepper's schedule without a fluid). The ghosts then reach
// the magnetic list's r_c + R_max / 4, the rebuild follows that list, and the contact pairs are
// filtered from it as verlet_list::follow does. Fixed dipoles and the tabulated model with fixed
// moments: every rank computes its ghosts' moments. Mutual dipoles by Jacobi (distributed_jacobi:
// the serial iterates, the stopping rule's sums reduced over ranks) or CG (distributed_cg: the
// moments to round-off), each exchanging the ghosts' values every iteration.
//
// Checkpoints: save() in parallel (each rank its owned particles, rank 0 an index), save_serial()
// in one file of dem_system's sections; load() reads either, or a dem_system's, on any rank count.
//
// Not yet: friction (its springs would migrate with their pairs), collision sub-stepping,
// Gauss-Seidel and the tabulated mutual model, and the fluid coupling across ranks
// (docs/parallel.md, "Not yet").
//
// Every public call is collective unless it says otherwise.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <limits>
#include <numeric>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/coupling/hydrodynamic_loads.hpp"
#include "mrfluid/coupling/scene_policies.hpp"
#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/dem/contact/critical_time_step.hpp"
#include "mrfluid/dem/contact_forces.hpp"
#include "mrfluid/dem/dem_system.hpp"
#include "mrfluid/dem/walls.hpp"
#include "mrfluid/integrate/central_difference.hpp"
#include "mrfluid/integrate/velocity_verlet.hpp"
#include "mrfluid/io/checkpoint.hpp"
#include "mrfluid/magnetic/conjugate_gradient.hpp"
#include "mrfluid/magnetic/cutoff_tabulated.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/jacobi.hpp"
#include "mrfluid/magnetic/magnetic_interaction.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/mpi/block_split.hpp"
#include "mrfluid/mpi/collective.hpp"
#include "mrfluid/mpi/distributed_cg.hpp"
#include "mrfluid/mpi/distributed_jacobi.hpp"

namespace mrfluid {

namespace detail {
/// The magnetic models distributed_dem takes: fixed dipoles and the cutoff-tabulated model with
/// fixed moments (each moment from its own radius: a rank computes its ghosts' moments itself),
/// and mutual dipoles solved by Jacobi or CG, which become distributed_jacobi or distributed_cg
/// (the iterations over the owned rows, the ghosts' values exchanged in each).
template <class M, class Exchange>
struct distributed_magnetism {
  static constexpr bool supported = false;
};
template <class Exchange>
struct distributed_magnetism<no_magnetism, Exchange> {
  static constexpr bool supported = true;
  using type = no_magnetism;
  static type make(no_magnetism m, Exchange) { return m; }
};
template <int Dim, class Real, class Exchange>
struct distributed_magnetism<fixed_dipole<Dim, Real>, Exchange> {
  static constexpr bool supported = true;
  using type = fixed_dipole<Dim, Real>;
  static type make(type m, Exchange) { return m; }
};
template <int Dim, class Real, class Exchange>
struct distributed_magnetism<cutoff_tabulated<Dim, Real, fixed_moments>, Exchange> {
  static constexpr bool supported = true;
  using type = cutoff_tabulated<Dim, Real, fixed_moments>;
  static type make(type m, Exchange) { return m; }
};
// The serial solver policy's distributed form.
template <class Solver, class Exchange>
struct distributed_solver {
  static constexpr bool supported = false;
};
template <class Exchange>
struct distributed_solver<jacobi, Exchange> {
  static constexpr bool supported = true;
  using type = distributed_jacobi<Exchange>;
};
template <class Exchange>
struct distributed_solver<conjugate_gradient, Exchange> {
  static constexpr bool supported = true;
  using type = distributed_cg<Exchange>;
};
template <int Dim, class Real, class Solver, class Exchange>
requires distributed_solver<Solver, Exchange>::supported struct distributed_magnetism<
    mutual_dipole<Dim, Real, Solver>, Exchange> {
  static constexpr bool supported = true;
  using solver_type = typename distributed_solver<Solver, Exchange>::type;
  using type = mutual_dipole<Dim, Real, solver_type>;
  static type make(mutual_dipole<Dim, Real, Solver> m, Exchange exchange) {
    typename type::params prm;
    static_cast<magnetic_model_params<Dim, Real>&>(prm) = m.parameters();
    prm.switch_start = m.parameters().switch_start;
    prm.predictor_order = m.parameters().predictor_order;
    // a failed solve throws on every rank (the stopping rule sees the same reduced values); the
    // sparse-LU fall-back is a serial factorisation of the whole system
    prm.failure = on_failure::throw_error;
    return type(prm, solver_type{m.solver().prm, exchange});
  }
};
}  // namespace detail

template <int Dim, ContactLaw Law, class Integ = central_difference, class Magnetic = no_magnetism>
class distributed_dem {
 public:
  using real = typename Law::real;
  using particles_type = particle_set<Dim, real>;
  using box_type = periodic_box<Dim, real>;
  using wall_type = flat_wall<Dim, real>;
  using vector = typename particles_type::vector;
  using integrator_type = bound_integrator_t<Integ, Dim, real>;
  using params = dem_params<real>;
  using coordinates = std::array<std::size_t, Dim>;
  static_assert(!FrictionalContactLawIn<Law, Dim>,
                "mrfluid::distributed_dem: normal contact laws only (friction's springs do not migrate yet)");
  static_assert(!MultipleTimeStepIntegrator<integrator_type, particles_type>,
                "mrfluid::distributed_dem: no collision sub-stepping (respa) yet");
  // integrators whose state is global (steps), not per particle: local indices change at migration
  static_assert(
      std::is_same_v<Integ, central_difference> || std::is_same_v<Integ, velocity_verlet>,
      "mrfluid::distributed_dem: central_difference or velocity_verlet (the overdamped integrator keeps "
      "per-particle reversal counts, which do not migrate yet)");
  /// Whether the particles carry a magnetic model (coupled_stepper's schedule without a fluid).
  static constexpr bool has_magnetism = !std::is_same_v<Magnetic, no_magnetism>;
  static_assert(
      detail::distributed_magnetism<Magnetic, int>::supported,
      "mrfluid::distributed_dem: fixed_dipole, cutoff_tabulated<Dim, Real, fixed_moments>, or mutual_dipole "
      "with jacobi or conjugate_gradient (Gauss-Seidel and the tabulated mutual model across ranks are not "
      "there yet)");
  using magnetic_type = Magnetic;

  /// Every rank passes the same whole particle set, box, laws, walls and params (as for one
  /// dem_system); each keeps what it owns and its ghosts. ranks: the rank grid, or all zero for
  /// the split with the smallest faces. Bad input: invalid_parameter on every rank.
  distributed_dem(MPI_Comm comm, const particles_type& all, const box_type& box, const Law& pair_law,
                  const Law& wall_law, std::vector<wall_type> walls, Integ integrator = {},
                  const params& prm = params{}, coordinates ranks = {}) requires(!has_magnetism)
      : distributed_dem(comm, all, box, pair_law, wall_law, std::move(walls), Magnetic{},
                        std::move(integrator), prm, ranks) {}

  /// With magnetism: the serial counterpart is coupled_stepper without a fluid (contacts filtered
  /// from the magnetic Verlet list of r_c + R_max / 4, then moments and magnetic forces).
  distributed_dem(MPI_Comm comm, const particles_type& all, const box_type& box, const Law& pair_law,
                  const Law& wall_law, std::vector<wall_type> walls, Magnetic magnetic, Integ integrator = {},
                  const params& prm = params{}, coordinates ranks = {})
      : distributed_dem(comm, all, box, pair_law, wall_law, std::move(walls), std::move(magnetic),
                        std::move(integrator), prm, ranks, nullptr) {}

  /// Blocks given as equal cells split over the ranks: e.g. a fluid lattice's nodes, h wide, split
  /// as distributed_fluid splits them, so that a rank owns the particles whose centre lies among
  /// the nodes it steps and holds every particle that reaches them (distributed_coupled_stepper).
  struct block_cells {
    block_split<Dim> split;
    std::array<real, Dim> width{};
  };
  /// The same with the blocks of `blocks` (their cells must tile the box).
  distributed_dem(MPI_Comm comm, const particles_type& all, const box_type& box, const Law& pair_law,
                  const Law& wall_law, std::vector<wall_type> walls, Magnetic magnetic, Integ integrator,
                  const params& prm, const block_cells& blocks)
      : distributed_dem(comm, all, box, pair_law, wall_law, std::move(walls), std::move(magnetic),
                        std::move(integrator), prm, coordinates{}, &blocks) {}

 private:
  distributed_dem(MPI_Comm comm, const particles_type& all, const box_type& box, const Law& pair_law,
                  const Law& wall_law, std::vector<wall_type> walls, Magnetic magnetic, Integ integrator,
                  const params& prm, coordinates ranks, const block_cells* blocks)
      : box_(box),
        walls_(std::move(walls)),
        pair_law_(pair_law),
        wall_law_(wall_law),
        integrator_(std::move(integrator)),
        magnetic_(detail::distributed_magnetism<Magnetic, moment_exchange>::make(std::move(magnetic),
                                                                                 moment_exchange{this})),
        prm_(prm),
        cells_(box, checked_range(all, box, prm)) {
    detail::mpi_check(MPI_Comm_dup(comm, &comm_), "MPI_Comm_dup");
    detail::mpi_check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    detail::mpi_check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
    try {
      set_up(all, ranks, blocks);
    } catch (...) {
      MPI_Comm_free(&comm_);  // the same input on every rank: every rank throws here
      throw;
    }
  }

 public:
  distributed_dem(const distributed_dem&) = delete;
  distributed_dem& operator=(const distributed_dem&) = delete;
  ~distributed_dem() {
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  }

 private:
  void set_up(const particles_type& all, coordinates ranks, const block_cells* blocks) {
    // the serial system's checks and constants, on the whole set (the same on every rank)
    const dem_system<Dim, Law, Integ> serial(all, box_, pair_law_, wall_law_, walls_, integrator_, prm_);
    r_max_ = serial.max_radius();
    m_min_ = *std::min_element(all.mass.begin(), all.mass.end());
    r_min_ = *std::min_element(all.radius.begin(), all.radius.end());
    if constexpr (has_magnetism) {
      // the serial magnetic list's checks and skin (coupled_stepper: a quarter of R_max)
      using interaction = magnetic_interaction<model_type>;
      const interaction serial_magnetism(magnetic_, box_, all, interaction::default_skin(r_max_));
      skin_ = serial_magnetism.pairs().skin();
      range_ = serial_magnetism.pairs().range();
      cells_.set_range(range_);
    } else {
      skin_ = prm_.skin_fraction * r_max_;
      range_ = real(2) * r_max_ + skin_;
    }
    contact_range_ = real(2) * r_max_ + skin_;
    n_global_ = all.size();
    cells_.set_grid_points(n_global_);
    split_grid(ranks, blocks);
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (owner_of(all.position[k]) != rank_) continue;
      copy_particle(all, k, p_);
      id_.push_back(k);
    }
    rebuild();
  }

 public:
  /// One step of size dt with contact forces only, as dem_system::step.
  void step(real dt) {
    step(dt, [](particles_type&) {});
  }
  /// The same with after_forces(local particles) called once the contact and magnetic forces are
  /// in, before the integrator's second half: where a coupled stepper adds the fluid's loads
  /// (coupled_stepper's schedule). It must leave positions and velocities as they are.
  template <class AfterForces>
  void step(real dt, AfterForces&& after_forces) {
    if (!forces_ready_) {
      compute_contacts();
      reference_energy_ = std::max(kinetic_energy() + potential_energy(), prm_.energy_scale);
      forces_ready_ = true;
    }
    check_time_step(dt, critical_time_step(), prm_.allow_above_critical_time_step);
    integrator_.pre_force(p_, dt);
    advance_walls(std::span<wall_type>(walls_), dt);
    const detail::image_folder<Dim, real> fold(box_);
    for (auto& x : p_.position) x = fold.wrap(x);
    if (needs_rebuild()) {
      rebuild();
    } else {
      forward_ghosts();
    }
    compute_contacts();
    after_forces(p_);
    integrator_.post_force(p_, dt);
    ++steps_;
    time_ += dt;
    check_overlap(dt);
    if (steps_ % prm_.check_interval == 0) check_energy(dt);
  }

  /// Rank 0: every particle in global order (the serial system's particles()); the others: empty.
  [[nodiscard]] particles_type gather_particles() const { return gather(false); }

  /// The walls with the force each takes from all particles, summed in particle order as
  /// dem_system does (the serial bits); on every rank.
  [[nodiscard]] std::vector<wall_type> gather_wall_forces() const {
    if (walls_loaded_) return walls_;  // as loaded, until the next step
    std::vector<double> mine;
    for (const auto& t : touches_) {
      mine.push_back(double(t.wall)), mine.push_back(double(t.id));
      for (int a = 0; a < Dim; ++a) mine.push_back(double(t.force[a]));
    }
    const std::vector<double> all = all_gather(mine);
    constexpr std::size_t width = 2 + Dim;
    std::vector<std::size_t> order(all.size() / width);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) {
      return std::pair(all[u * width], all[u * width + 1]) < std::pair(all[v * width], all[v * width + 1]);
    });
    std::vector<wall_type> walls = walls_;
    for (auto& w : walls) w.force = vector::Zero();
    for (const std::size_t k : order) {
      vector f;
      for (int a = 0; a < Dim; ++a) f[a] = real(all[k * width + 2 + std::size_t(a)]);
      walls[std::size_t(all[k * width])].force -= f;
    }
    return walls;
  }

  /// Kinetic energy of all particles (summed over ranks: not the serial order).
  [[nodiscard]] real kinetic_energy() const {
    real e = 0;
    for (const std::uint32_t i : owned_)
      e += real(0.5) * p_.mass[i] * p_.velocity[i].squaredNorm() +
           real(0.5) * p_.inertia[i] * angular_square(p_.omega[i]);
    return sum(e);
  }
  /// Elastic energy in the pair and wall contacts (each pair counted once, on the owner of its
  /// lower index).
  [[nodiscard]] real potential_energy() const {
    std::vector<index_pair> once;
    for (const index_pair& pr : pairs_)
      if (owned_flag_[pr.i]) once.push_back(pr);
    const real e = contact_energy(std::span<const index_pair>(once), p_, box_, pair_law_) +
                   wall_contact_energy(std::span<const wall_type>(walls_), p_, wall_law_,
                                       std::span<const std::uint32_t>(owned_));
    return sum(e);
  }
  /// Pair and wall contacts of the last force evaluation, over all ranks.
  [[nodiscard]] std::size_t contacts() const {
    // pairs with a ghost are held on both ranks: each counted on the owner of its lower index
    unsigned long long mine = wall_contacts_, all = 0;
    for (const index_pair& pr : pairs_) {
      if (!owned_flag_[pr.i]) continue;
      const real r = box_.minimum_image(p_.position[pr.i], p_.position[pr.j]).norm();
      mine += (p_.radius[pr.i] + p_.radius[pr.j] - r > real(0)) ? 1 : 0;
    }
    detail::mpi_check(MPI_Allreduce(&mine, &all, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm_), "MPI_Allreduce");
    return std::size_t(all);
  }

  /// Eq. 2.10 for the stiffest contact, as dem_system::critical_time_step (the same on every rank).
  [[nodiscard]] real critical_time_step() const {
    const real overlap = std::max(prm_.characteristic_overlap, max_overlap_ratio_) * r_max_;
    real dt = mrfluid::critical_time_step(pair_law_, real(0.5) * r_max_, real(0.5) * m_min_, overlap);
    if (!walls_.empty()) dt = std::min(dt, mrfluid::critical_time_step(wall_law_, r_max_, m_min_, overlap));
    return dt;
  }
  [[nodiscard]] real recommended_time_step() const {
    return real(default_safety_factor) * critical_time_step();
  }

  // ---- this rank's part (not collective) ---------------------------------------------------------
  /// Owned and ghost particles, in global-index order; forces are complete on owned ones only.
  [[nodiscard]] const particles_type& local_particles() const noexcept { return p_; }
  /// The global index of every local particle.
  [[nodiscard]] const std::vector<std::uint64_t>& global_indices() const noexcept { return id_; }
  /// The local indices of the owned particles.
  [[nodiscard]] const std::vector<std::uint32_t>& owned() const noexcept { return owned_; }
  [[nodiscard]] std::size_t ghosts() const noexcept { return p_.size() - owned_.size(); }
  /// The ranks along each axis.
  [[nodiscard]] const coordinates& rank_grid() const noexcept { return split_.ranks; }
  /// The ranks this one exchanges ghosts with.
  [[nodiscard]] const std::vector<int>& neighbour_ranks() const noexcept { return neighbours_; }
  [[nodiscard]] std::size_t rebuilds() const noexcept { return rebuilds_; }
  /// Moment-solver iterations summed over the run (0 for fixed dipoles; the same on every rank).
  [[nodiscard]] long long magnetic_iterations() const noexcept { return magnetic_iterations_; }
  [[nodiscard]] std::size_t steps() const noexcept { return steps_; }
  [[nodiscard]] real time() const noexcept { return time_; }
  [[nodiscard]] std::size_t size() const noexcept { return n_global_; }
  [[nodiscard]] MPI_Comm communicator() const noexcept { return comm_; }
  [[nodiscard]] const box_type& box() const noexcept { return box_; }
  [[nodiscard]] real max_radius() const noexcept { return r_max_; }
  /// Collective: the walls with their forces of the last step (gather_wall_forces; dem_system's
  /// walls(), for code written against it, e.g. observe/wall_stress.hpp).
  [[nodiscard]] std::vector<wall_type> walls() const { return gather_wall_forces(); }

  // ---- what a coupled stepper needs (not collective unless said) -------------------------------
  /// From now on each local particle carries a hydrodynamic load (held_loads(): the loads of the
  /// last fluid step, held over its DEM sub-steps), moved with its particle at a rebuild, and the
  /// ghosts' angular velocities are forwarded every step with their positions and velocities (the
  /// fluid's coverage map moves with them).
  void carry_loads() {
    carry_ = true;
    held_.resize(p_.size());
  }
  /// The carried loads, one per local particle (valid until the next rebuild reorders them).
  [[nodiscard]] hydrodynamic_loads<Dim, real>& held_loads() noexcept { return held_; }
  [[nodiscard]] const hydrodynamic_loads<Dim, real>& held_loads() const noexcept { return held_; }
  /// Collective: adds the ghosts' values of `fields` (arrays over the local particles) into their
  /// owners' (forward's reverse): each owner adds what the other ranks summed for it, in
  /// neighbour order after its own part. E.g. the fluid's loads on a particle that reaches over
  /// several ranks' nodes.
  template <class... Fields>
  void reverse_add(Fields&... fields) {
    const std::size_t n = neighbours_.size();
    constexpr std::size_t width = (components<typename Fields::value_type>() + ...);
    ghost_out_.resize(n), ghost_in_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      ghost_out_[k].clear();
      for (const std::uint32_t i : recv_[k]) (put(ghost_out_[k], fields[i]), ...);
      ghost_in_[k].resize(send_[k].size() * width);
    }
    exchange(ghost_out_, ghost_in_, true);
    for (std::size_t k = 0; k < n; ++k) {
      const double* at = ghost_in_[k].data();
      for (const std::uint32_t i : send_[k]) (add(at, fields[i]), ...);
    }
  }

  /// Writes the whole state in parallel: each rank its owned particles (with their global indices
  /// and reference positions) into "<path>.part<rank>", rank 0 the index "<path>" (the walls, the
  /// integrator, the clocks, the part count). Each file is written whole or not at all
  /// (checkpoint_writer), and load() refuses parts whose step differs from the index's, so an
  /// interrupted save never restarts. load() reads it on any rank count.
  void save(const std::filesystem::path& path) const {
    const std::vector<wall_type> walls = gather_wall_forces();
    std::exception_ptr error;
    try {
      checkpoint_writer w;
      particles_type mine;
      select_into(p_, owned_, mine);
      mine.save(w, "particles.");
      std::vector<std::uint64_t> ids;
      std::vector<vector> reference;
      for (const std::uint32_t i : owned_) ids.push_back(id_[i]), reference.push_back(reference_[i]);
      w.add("ids", ids);
      w.add("neighbours.reference", reference);
      w.add_scalar("steps", static_cast<std::uint64_t>(steps_));
      w.write(part_path(path, rank_));
    } catch (...) {
      error = std::current_exception();
    }
    detail::agree_or_throw(comm_, error, "distributed_dem", "save");
    try {
      if (rank_ == 0) {
        checkpoint_writer w;
        w.add_scalar("parts", static_cast<std::uint64_t>(size_));
        w.add_scalar("particles.count", static_cast<std::uint64_t>(n_global_));
        add_global_sections(w, walls);
        w.write(path);
      }
    } catch (...) {
      error = std::current_exception();
    }
    detail::agree_or_throw(comm_, error, "distributed_dem", "save");
  }

  /// Writes the whole state from rank 0 into one file in dem_system's checkpoint sections (prefix
  /// ""): a serial dem_system built from the same set-up loads it, and so does load() on any rank
  /// count.
  void save_serial(const std::filesystem::path& path) const {
    const particles_type all = gather(false);
    const particles_type reference = gather(true);
    const std::vector<wall_type> walls = gather_wall_forces();
    std::exception_ptr error;
    try {
      if (rank_ == 0) {
        checkpoint_writer w;
        all.save(w, "particles.");
        // the serial list at the last rebuild: the same search of the same reference positions
        cell_list<Dim, real> search(box_, range_);
        std::vector<std::uint32_t> flat;
        for (const index_pair& pr : search.find_pairs(reference.position))
          flat.push_back(pr.i), flat.push_back(pr.j);
        w.add("neighbours.pairs", flat);
        w.add("neighbours.reference", reference.position);
        add_global_sections(w, walls);
        w.write(path);
      }
    } catch (...) {
      error = std::current_exception();
    }
    detail::agree_or_throw(comm_, error, "distributed_dem", "save");
  }

  /// Restores a checkpoint of save(), save_serial() or a serial dem_system (prefix "") of the same
  /// set-up, on any rank count; every rank reads the index and every part. The run goes on bit for
  /// bit: the owners and the pairs are those of the saved reference positions, as at the saved
  /// run's last rebuild. Refused (io_error, invalid_parameter naming the section, on every rank)
  /// leaves this unchanged.
  void load(const std::filesystem::path& path) {
    particles_type all;
    std::vector<vector> reference, point, velocity, force;
    std::uint8_t valid = 0, ready = 0;
    std::uint64_t rebuilds = 0, steps = 0;
    double time = 0, energy = 0;
    integrator_type integrator = integrator_;
    std::exception_ptr error;
    try {
      const checkpoint_reader r(path);
      if (r.has("parts")) {
        read_parts(path, r, all, reference);
      } else {
        all.load(r, "particles.");
        r.read("neighbours.reference", reference);
      }
      require(all.size() == n_global_, "particles (count)", all.size(),
              "the checkpoint holds another particle count than this system's " + std::to_string(n_global_));
      for (std::size_t k = 0; k < all.size(); ++k)
        require(real(2) * all.radius[k] <= real(2) * r_max_, "particles.radius[" + std::to_string(k) + "]",
                all.radius[k], "must not exceed the largest radius at construction, which sized the search");
      r.read("walls.point", point), r.read("walls.velocity", velocity), r.read("walls.force", force);
      require(
          point.size() == walls_.size() && velocity.size() == walls_.size() && force.size() == walls_.size(),
          "walls (count)", point.size(), "must equal the walls of this system");
      valid = r.template scalar<std::uint8_t>("neighbours.valid");
      rebuilds = r.template scalar<std::uint64_t>("neighbours.rebuilds");
      require(valid == 0 || reference.size() == n_global_, "neighbours.reference (count)", reference.size(),
              "must equal the particle count");
      for (const auto& x : reference)
        require(x.allFinite(), "neighbours.reference", x.transpose(), "must be finite");
      if constexpr (requires { integrator.load(r, ""); }) integrator.load(r, "integrator.");
      steps = r.template scalar<std::uint64_t>("steps");
      time = r.template scalar<double>("time");
      energy = r.template scalar<double>("reference_energy");
      ready = r.template scalar<std::uint8_t>("forces_ready");
      require(std::isfinite(time), "time", time, "must be finite");
      require(energy >= 0 && std::isfinite(energy), "reference_energy", energy,
              "must be non-negative and finite");
    } catch (...) {
      error = std::current_exception();
    }
    detail::agree_or_throw(comm_, error, "distributed_dem", "load");
    for (std::size_t k = 0; k < walls_.size(); ++k)
      walls_[k].point = point[k], walls_[k].velocity = velocity[k], walls_[k].force = force[k];
    integrator_ = integrator;
    steps_ = std::size_t(steps), time_ = real(time), reference_energy_ = real(energy);
    forces_ready_ = ready != 0;
    // the saved run's last rebuild: owners and ghosts of the reference positions, then the state
    const bool at_reference = valid != 0;
    p_ = particles_type{}, id_.clear(), owned_flag_.clear();
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (owner_of(at_reference ? reference[k] : all.position[k]) != rank_) continue;
      copy_particle(all, k, p_);
      if (at_reference) p_.position.back() = reference[k];
      id_.push_back(k);
    }
    if (carry_) held_.resize(p_.size());  // held over a fluid step's sub-steps only: none between steps
    rebuild();
    for (std::size_t i = 0; i < p_.size(); ++i) p_.position[i] = all.position[id_[i]];
    rebuilds_ = std::size_t(rebuilds);
    // the overlap statistics of the saved state (the time-step check); forces and walls' forces
    // stay as saved (velocity Verlet's were evaluated at the half-step velocity)
    compute_contacts();
    for (std::size_t i = 0; i < p_.size(); ++i)
      p_.force[i] = all.force[id_[i]], p_.torque[i] = all.torque[id_[i]];
    for (std::size_t k = 0; k < walls_.size(); ++k) walls_[k].force = force[k];
    walls_loaded_ = true;
  }

 private:
  // ---- checkpoint sections -----------------------------------------------------------------------
  [[nodiscard]] static std::filesystem::path part_path(const std::filesystem::path& path, int rank) {
    return path.string() + ".part" + std::to_string(rank);
  }
  // The sections of the whole system (dem_system's names): walls, list clock, integrator, clocks.
  void add_global_sections(checkpoint_writer& w, const std::vector<wall_type>& walls) const {
    std::vector<vector> point, velocity, force;
    for (const auto& wall : walls)
      point.push_back(wall.point), velocity.push_back(wall.velocity), force.push_back(wall.force);
    w.add("walls.point", point), w.add("walls.velocity", velocity), w.add("walls.force", force);
    w.add_scalar("neighbours.valid", std::uint8_t{1});
    w.add_scalar("neighbours.rebuilds", static_cast<std::uint64_t>(rebuilds_));
    if constexpr (requires { integrator_.save(w, ""); }) integrator_.save(w, "integrator.");
    w.add_scalar("steps", static_cast<std::uint64_t>(steps_));
    w.add_scalar("time", static_cast<double>(time_));
    w.add_scalar("reference_energy", static_cast<double>(reference_energy_));
    w.add_scalar("forces_ready", std::uint8_t{forces_ready_});
  }
  // save()'s parts, every one of them, into the whole set and its reference positions in global
  // order; each part's step must be the index's, and every particle must come exactly once.
  void read_parts(const std::filesystem::path& path, const checkpoint_reader& index, particles_type& all,
                  std::vector<vector>& reference) const {
    const auto parts = index.template scalar<std::uint64_t>("parts");
    const auto count = index.template scalar<std::uint64_t>("particles.count");
    const auto steps = index.template scalar<std::uint64_t>("steps");
    require(count == n_global_, "particles (count)", count,
            "the checkpoint holds another particle count than this system's " + std::to_string(n_global_));
    std::vector<std::uint32_t> order(n_global_, std::numeric_limits<std::uint32_t>::max());
    particles_type joined;
    std::vector<vector> joined_reference;
    for (std::uint64_t k = 0; k < parts; ++k) {
      const checkpoint_reader r(part_path(path, int(k)));
      const auto part_steps = r.template scalar<std::uint64_t>("steps");
      require(part_steps == steps, "checkpoint part " + std::to_string(k) + " steps", part_steps,
              "differs from the index's " + std::to_string(steps) + " (an interrupted save)");
      particles_type mine;
      mine.load(r, "particles.");
      std::vector<std::uint64_t> ids;
      std::vector<vector> ref;
      r.read("ids", ids), r.read("neighbours.reference", ref);
      require(ids.size() == mine.size() && ref.size() == mine.size(),
              "checkpoint part " + std::to_string(k) + " ids", ids.size(),
              "one index and one reference position per particle");
      for (std::size_t i = 0; i < ids.size(); ++i) {
        require(ids[i] < n_global_ && order[ids[i]] == std::numeric_limits<std::uint32_t>::max(),
                "checkpoint part " + std::to_string(k) + " particle index", ids[i],
                "must name a particle of this system, once");
        order[ids[i]] = std::uint32_t(joined.size());
        copy_particle(mine, i, joined);
        joined_reference.push_back(ref[i]);
      }
    }
    require(joined.size() == n_global_, "checkpoint parts (particles)", joined.size(),
            "must hold every one of the " + std::to_string(n_global_) + " particles");
    select_into(joined, order, all);
    gather_into(joined_reference, order, reference);
  }

  // ---- set-up ----------------------------------------------------------------------------------
  static real checked_range(const particles_type& all, const box_type& box, const params& prm) {
    require(!all.empty(), "particles.size()", all.size(), "must be positive");
    require(prm.skin_fraction >= real(0) && std::isfinite(prm.skin_fraction), "skin_fraction",
            prm.skin_fraction, "must be non-negative and finite");
    all.validate();
    const real r_max = *std::max_element(all.radius.begin(), all.radius.end());
    const real range = real(2) * r_max + prm.skin_fraction * r_max;
    for (int a = 0; a < Dim; ++a) {
      if (box.periodic(a) && !(range <= real(0.5) * box.length()[a]))
        throw_invalid("2 R_max + skin_fraction R_max (contact search range)", range,
                      "must fit half the periodic box length along axis " + std::to_string(a));
    }
    return range;
  }

  // The rank grid over the box's search cells, this rank's block and its neighbour ranks.
  void split_grid(coordinates ranks, const block_cells* blocks) {
    if (blocks != nullptr) {
      split_ = blocks->split;
      for (int a = 0; a < Dim; ++a) {
        const auto u = std::size_t(a);
        const real w = blocks->width[u], length = w * real(split_.global[u]);
        require(
            w > real(0) && std::abs(length - box_.length()[a]) <= real(1e-9) * box_.length()[a],
            "block_cells.width[" + std::to_string(a) + "]", w,
            "times the cells along that axis must equal the box length " + detail::to_text(box_.length()[a]));
        width_[u] = w;
      }
    } else {
      coordinates cells{};
      for (int a = 0; a < Dim; ++a)
        cells[a] = std::max<std::size_t>(1, std::size_t(std::floor(double(box_.length()[a] / range_))));
      const bool given = std::any_of(ranks.begin(), ranks.end(), [](std::size_t r) { return r != 0; });
      split_ = given ? block_split<Dim>::with_ranks(cells, ranks)
                     : block_split<Dim>::best(cells, std::size_t(size_));
      for (int a = 0; a < Dim; ++a) width_[a] = box_.length()[a] / real(cells[a]);
    }
    require(split_.rank_count() == std::size_t(size_), "ranks", split_.rank_count(),
            "the rank grid must hold exactly the communicator's " + std::to_string(size_) + " ranks");
    for (int r = 0; r < size_; ++r) {
      if (r != rank_ && blocks_within_range(r)) neighbours_.push_back(r);
    }
  }

  [[nodiscard]] coordinates coordinates_of(int rank) const {
    coordinates c{};
    std::size_t rest = std::size_t(rank);
    for (int a = Dim - 1; a >= 0; --a) c[a] = rest % split_.ranks[a], rest /= split_.ranks[a];
    return c;
  }
  [[nodiscard]] int rank_of(const coordinates& c) const {
    std::size_t r = 0;
    for (int a = 0; a < Dim; ++a) r = r * split_.ranks[a] + c[a];
    return int(r);
  }
  // Block `c`'s extent along axis a, in box coordinates.
  [[nodiscard]] std::pair<real, real> interval(int a, std::size_t c) const {
    const real lo = box_.lower()[a] + width_[a] * real(split_.offset(std::size_t(a), c));
    return {lo, lo + width_[a] * real(split_.extent(std::size_t(a), c))};
  }
  // Distance along axis a from x to block coordinate c (the nearest image on a periodic axis).
  [[nodiscard]] real axis_distance(int a, real x, std::size_t c) const {
    const auto [lo, hi] = interval(a, c);
    real t = x - real(0.5) * (lo + hi);
    if (box_.periodic(a)) t -= box_.length()[a] * std::round(t / box_.length()[a]);
    return std::max(real(0), std::abs(t) - real(0.5) * (hi - lo));
  }
  // Whether x is closer than the contact range to `rank`'s block (with a margin of round-off:
  // a ghost too many costs nothing, one too few a contact).
  [[nodiscard]] bool within_range(const vector& x, int rank) const {
    const coordinates c = coordinates_of(rank);
    real d2 = 0;
    for (int a = 0; a < Dim; ++a) {
      const real d = axis_distance(a, x[a], c[a]);
      d2 += d * d;
    }
    const real reach = range_ * real(1 + 1e-9);
    return d2 < reach * reach;
  }
  [[nodiscard]] bool blocks_within_range(int rank) const {
    const coordinates mine = coordinates_of(rank_), other = coordinates_of(rank);
    real d2 = 0;
    for (int a = 0; a < Dim; ++a) {
      const auto [lo, hi] = interval(a, mine[a]);
      const auto [olo, ohi] = interval(a, other[a]);
      real gap = std::numeric_limits<real>::max();
      for (int shift = -1; shift <= 1; ++shift) {
        if (shift != 0 && !box_.periodic(a)) continue;
        const real s = real(shift) * box_.length()[a];
        gap = std::min(gap, std::max({real(0), olo + s - hi, lo - (ohi + s)}));
      }
      d2 += gap * gap;
    }
    const real reach = range_ * real(1 + 1e-9);
    return d2 < reach * reach;
  }
  // The rank whose block holds x (clamped along walled axes, where particles may sit outside).
  [[nodiscard]] int owner_of(const vector& x) const {
    const vector xw = box_.wrap(x);
    coordinates c{};
    for (int a = 0; a < Dim; ++a) {
      const std::size_t n = split_.global[std::size_t(a)];
      const real s = (xw[a] - box_.lower()[a]) / width_[a];
      std::size_t cell = 0;  // also NaN
      if (s >= real(n)) {
        cell = n - 1;
      } else if (s > real(0)) {
        cell = std::min(std::size_t(s), n - 1);
      }
      c[a] = split_.owner(std::size_t(a), cell);
    }
    return rank_of(c);
  }

  // ---- particles as records (migration, ghosts, gathers) -------------------------------------------
  static void copy_particle(const particles_type& from, std::size_t k, particles_type& to) {
    to.position.push_back(from.position[k]), to.velocity.push_back(from.velocity[k]);
    to.omega.push_back(from.omega[k]), to.force.push_back(from.force[k]), to.torque.push_back(from.torque[k]);
    to.moment.push_back(from.moment[k]), to.radius.push_back(from.radius[k]), to.mass.push_back(from.mass[k]);
    to.inertia.push_back(from.inertia[k]), to.damping.push_back(from.damping[k]);
    to.angular_damping.push_back(from.angular_damping[k]);
  }
  template <class T>
  static void put(std::vector<double>& out, const T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      out.push_back(double(v));
    } else {
      for (Eigen::Index a = 0; a < v.size(); ++a) out.push_back(double(v[a]));
    }
  }
  template <class T>
  static constexpr std::size_t components() {
    if constexpr (std::is_arithmetic_v<T>) {
      return 1;
    } else {
      return std::size_t(T::SizeAtCompileTime);
    }
  }
  template <class T>
  static void add(const double*& in, T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      v += T(*in++);
    } else {
      for (Eigen::Index a = 0; a < v.size(); ++a) v[a] += real(*in++);
    }
  }
  template <class T>
  static void take(const double*& in, T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      v = T(*in++);
    } else {
      for (Eigen::Index a = 0; a < v.size(); ++a) v[a] = real(*in++);
    }
  }
  void pack(std::size_t i, std::vector<double>& out, bool reference = false) const {
    put(out, reference ? reference_[i] : p_.position[i]), put(out, p_.velocity[i]), put(out, p_.omega[i]);
    put(out, p_.force[i]), put(out, p_.torque[i]), put(out, p_.moment[i]), put(out, p_.radius[i]);
    put(out, p_.mass[i]), put(out, p_.inertia[i]), put(out, p_.damping[i]), put(out, p_.angular_damping[i]);
    if (carry_) put(out, held_.force[i]), put(out, held_.torque[i]);
    out.push_back(double(id_[i]));
  }
  // Appends the records of `in` to (p, ids), and their carried loads to *held (with carry_).
  void unpack(const std::vector<double>& in, particles_type& p, std::vector<std::uint64_t>& ids,
              hydrodynamic_loads<Dim, real>* held) const {
    for (const double* at = in.data(); at < in.data() + in.size();) {
      const std::size_t k = p.size();
      p.position.emplace_back(), p.velocity.emplace_back(), p.omega.emplace_back(), p.force.emplace_back();
      p.torque.emplace_back(), p.moment.emplace_back(), p.radius.emplace_back(), p.mass.emplace_back();
      p.inertia.emplace_back(), p.damping.emplace_back(), p.angular_damping.emplace_back();
      take(at, p.position[k]), take(at, p.velocity[k]), take(at, p.omega[k]), take(at, p.force[k]);
      take(at, p.torque[k]), take(at, p.moment[k]), take(at, p.radius[k]), take(at, p.mass[k]);
      take(at, p.inertia[k]), take(at, p.damping[k]), take(at, p.angular_damping[k]);
      if (carry_) {
        held->force.emplace_back(), held->torque.emplace_back();
        take(at, held->force.back()), take(at, held->torque.back());
      }
      ids.push_back(std::uint64_t(*at++));
    }
  }

  // out[k] to neighbours_[k], in[k] from neighbours_[k]; with sized, in[k] already has its size.
  void exchange(const std::vector<std::vector<double>>& out, std::vector<std::vector<double>>& in,
                bool sized) const {
    const std::size_t n = neighbours_.size();
    in.resize(n);
    requests_.assign(2 * n, MPI_REQUEST_NULL);
    if (!sized) {
      std::vector<unsigned long long> send(n), recv(n);
      for (std::size_t k = 0; k < n; ++k) {
        send[k] = out[k].size();
        detail::mpi_check(
            MPI_Irecv(&recv[k], 1, MPI_UNSIGNED_LONG_LONG, neighbours_[k], 1, comm_, &requests_[k]),
            "MPI_Irecv (counts)");
        detail::mpi_check(
            MPI_Isend(&send[k], 1, MPI_UNSIGNED_LONG_LONG, neighbours_[k], 1, comm_, &requests_[n + k]),
            "MPI_Isend (counts)");
      }
      detail::mpi_check(MPI_Waitall(int(2 * n), requests_.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
      for (std::size_t k = 0; k < n; ++k) in[k].resize(std::size_t(recv[k]));
    }
    for (std::size_t k = 0; k < n; ++k) {
      detail::mpi_check(
          MPI_Irecv(in[k].data(), int(in[k].size()), MPI_DOUBLE, neighbours_[k], 2, comm_, &requests_[k]),
          "MPI_Irecv");
      detail::mpi_check(MPI_Isend(out[k].data(), int(out[k].size()), MPI_DOUBLE, neighbours_[k], 2, comm_,
                                  &requests_[n + k]),
                        "MPI_Isend");
    }
    detail::mpi_check(MPI_Waitall(int(2 * n), requests_.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
  }

  // ---- the neighbour-list rebuild ----------------------------------------------------------------
  // The serial Verlet test, over all ranks: some particle moved more than half the skin.
  [[nodiscard]] bool needs_rebuild() const {
    if (skin_ == real(0)) return true;  // as verlet_list: no skin, a search every step
    const real limit = real(0.5) * skin_, limit2 = limit * limit;
    int moved = 0;
    for (const std::uint32_t i : owned_) {
      const real d2 = box_.minimum_image(reference_[i], p_.position[i]).squaredNorm();
      if (!(d2 <= limit2)) {  // also NaN: rebuild (the checks report the NaN)
        moved = 1;
        break;
      }
    }
    int any = 0;
    detail::mpi_check(MPI_Allreduce(&moved, &any, 1, MPI_INT, MPI_LOR, comm_), "MPI_Allreduce (rebuild)");
    return any != 0;
  }

  // Migration, ghosts, the local pair list and the ghost exchange lists (file comment).
  void rebuild() {
    const std::size_t n = neighbours_.size();
    // the per-neighbour buffers are members that keep their capacity from rebuild to rebuild
    std::vector<std::vector<double>>&out = rebuild_out_, &in = rebuild_in_;
    out.resize(n);
    for (auto& records : out) records.clear();
    // 1. owned particles that left the block go to their new owner; ghosts are dropped
    std::vector<std::uint32_t>& stay = scratch_;
    stay.clear();
    int lost = -1;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      if (!owned_flag_.empty() && !owned_flag_[i]) continue;
      const int owner = owner_of(p_.position[i]);
      if (owner == rank_) {
        stay.push_back(std::uint32_t(i));
        continue;
      }
      const auto at = std::find(neighbours_.begin(), neighbours_.end(), owner);
      if (at == neighbours_.end()) {
        lost = int(id_[i]);
        continue;
      }
      pack(i, out[std::size_t(at - neighbours_.begin())]);
    }
    int worst = -1;
    detail::mpi_check(MPI_Allreduce(&lost, &worst, 1, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce (migration)");
    if (worst >= 0)
      throw instability_error("mrfluid: distributed_dem: particle " + std::to_string(worst) +
                                  " moved beyond the neighbouring blocks between two rebuilds (step " +
                                  std::to_string(steps_) + ")",
                              steps_);
    select_into(p_, stay, staging_);
    gather_into(id_, stay, staged_id_);
    std::swap(p_, staging_), std::swap(id_, staged_id_);
    select_held(stay);
    if (n > 0) {
      exchange(out, in, false);
      runs_.assign(1, 0);
      for (const auto& records : in) runs_.push_back(p_.size()), unpack(records, p_, id_, &held_);
      sort_by_index(nullptr);
    }
    // 2. the owned particles each neighbour needs as ghosts, in index order
    std::vector<std::vector<std::uint64_t>>&sent_ids = sent_ids_, &received_ids = received_ids_;
    sent_ids.resize(n), received_ids.resize(n);
    for (std::size_t k = 0; k < n; ++k) sent_ids[k].clear(), received_ids[k].clear();
    owned_flag_.assign(p_.size(), 1);
    for (std::size_t k = 0; k < n; ++k) {
      out[k].clear();
      for (std::size_t i = 0; i < p_.size(); ++i)
        if (within_range(p_.position[i], neighbours_[k])) pack(i, out[k]), sent_ids[k].push_back(id_[i]);
    }
    if (n > 0) {
      exchange(out, in, false);
      runs_.assign(1, 0);
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t before = id_.size();
        runs_.push_back(before);
        unpack(in[k], p_, id_, &held_);
        received_ids[k].assign(id_.begin() + std::ptrdiff_t(before), id_.end());
      }
      owned_flag_.resize(p_.size(), 0);
      sort_by_index(&owned_flag_);
    }
    owned_.clear();
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (owned_flag_[i]) owned_.push_back(std::uint32_t(i));
    // 3. the exchange lists, as local indices
    const auto local = [this](std::uint64_t id) {
      return std::uint32_t(std::lower_bound(id_.begin(), id_.end(), id) - id_.begin());
    };
    send_.resize(n), recv_.resize(n);
    for (std::size_t k = 0; k < n; ++k) send_[k].clear(), recv_[k].clear();
    for (std::size_t k = 0; k < n; ++k) {
      for (const auto id : sent_ids[k]) send_[k].push_back(local(id));
      for (const auto id : received_ids[k]) recv_[k].push_back(local(id));
    }
    // 4. the serial list's pairs that touch an owned particle, in the serial order
    // (with magnetism the magnetic list, and the contacts filtered from it as verlet_list::follow)
    cells_.find_pairs(p_.position, all_pairs_);
    std::vector<index_pair>& searched = has_magnetism ? magnetic_pairs_ : pairs_;
    searched.clear();
    for (const index_pair& pr : all_pairs_)
      if (owned_flag_[pr.i] || owned_flag_[pr.j]) searched.push_back(pr);
    if constexpr (has_magnetism) {
      const real range2 = contact_range_ * contact_range_;
      const detail::image_folder<Dim, real> fold(box_);
      pairs_.clear();
      for (const index_pair& pr : magnetic_pairs_)
        if (fold.minimum_image(p_.position[pr.i], p_.position[pr.j]).squaredNorm() < range2)
          pairs_.push_back(pr);
    }
    reference_ = p_.position;
    ++rebuilds_;
  }

  // Sorts the local particles (and `flag`) by global index, merging the sorted runs that start at
  // runs_ (the owned ones, then each neighbour's); the arrays keep their capacity.
  void sort_by_index(std::vector<std::uint8_t>* flag) {
    if (std::is_sorted(id_.begin(), id_.end())) return;
    std::vector<std::uint32_t>& order = scratch_;
    order.resize(id_.size());
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    const auto by_id = [&](std::uint32_t u, std::uint32_t v) { return id_[u] < id_[v]; };
    for (std::size_t r = 1; r < runs_.size(); ++r)
      std::inplace_merge(order.begin(), order.begin() + std::ptrdiff_t(runs_[r]),
                         order.begin() + std::ptrdiff_t(r + 1 < runs_.size() ? runs_[r + 1] : order.size()),
                         by_id);
    select_into(p_, order, staging_);
    gather_into(id_, order, staged_id_);
    std::swap(p_, staging_), std::swap(id_, staged_id_);
    select_held(order);
    if (flag) {
      gather_into(*flag, order, staged_flag_);
      std::swap(*flag, staged_flag_);
    }
  }
  template <class T>
  static void gather_into(const std::vector<T>& from, std::span<const std::uint32_t> which,
                          std::vector<T>& out) {
    out.resize(which.size());
    for (std::size_t k = 0; k < which.size(); ++k) out[k] = from[which[k]];
  }
  // The particles `which` of p, in that order, array by array into `out`.
  static void select_into(const particles_type& p, std::span<const std::uint32_t> which,
                          particles_type& out) {
    gather_into(p.position, which, out.position), gather_into(p.velocity, which, out.velocity);
    gather_into(p.omega, which, out.omega), gather_into(p.force, which, out.force);
    gather_into(p.torque, which, out.torque), gather_into(p.moment, which, out.moment);
    gather_into(p.radius, which, out.radius), gather_into(p.mass, which, out.mass);
    gather_into(p.inertia, which, out.inertia), gather_into(p.damping, which, out.damping);
    gather_into(p.angular_damping, which, out.angular_damping);
  }

  // The carried loads of the particles `which`, in that order (with carry_).
  void select_held(std::span<const std::uint32_t> which) {
    if (!carry_) return;
    gather_into(held_.force, which, staged_held_.force),
        gather_into(held_.torque, which, staged_held_.torque);
    std::swap(held_.force, staged_held_.force), std::swap(held_.torque, staged_held_.torque);
  }

  // Every step without a rebuild: the owners' positions and velocities into their ghosts (and
  // angular velocities, for a coupled stepper's coverage map).
  void forward_ghosts() {
    if (carry_) {
      forward(p_.position, p_.velocity, p_.omega);
    } else {
      forward(p_.position, p_.velocity);
    }
  }
  // The owners' values of `fields` (arrays of vectors over the local particles) into their ghosts.
  template <class... Fields>
  void forward(Fields&... fields) {
    const std::size_t n = neighbours_.size();
    ghost_out_.resize(n), ghost_in_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      ghost_out_[k].clear();
      for (const std::uint32_t i : send_[k]) (put(ghost_out_[k], fields[i]), ...);
      ghost_in_[k].resize(recv_[k].size() * (components<typename Fields::value_type>() + ...));
    }
    exchange(ghost_out_, ghost_in_, true);
    for (std::size_t k = 0; k < n; ++k) {
      const double* at = ghost_in_[k].data();
      for (const std::uint32_t i : recv_[k]) (take(at, fields[i]), ...);
    }
  }

  // ---- forces and checks ------------------------------------------------------------------------
  void compute_contacts() {
    walls_loaded_ = false;
    p_.clear_forces();
    contact_statistics<real> stats{};
    accumulate_contact_forces(std::span<const index_pair>(pairs_), p_, box_, pair_law_, r_max_, stats);
    touches_.clear();
    contact_statistics<real> wall_stats{};
    if (!walls_.empty()) {
      accumulate_wall_forces(std::span<wall_type>(walls_), p_, wall_law_, wall_stats,
                             std::span<const std::uint32_t>(owned_),
                             [this](std::size_t w, std::size_t i, const vector& f) {
                               touches_.push_back({w, id_[i], f});
                             });
    }
    wall_contacts_ = wall_stats.contacts;
    if constexpr (has_magnetism) {  // every local particle's moment: the ghosts' enter the owned forces
      magnetic_iterations_ +=
          magnetic_.update_moments(p_, box_, std::span<const index_pair>(magnetic_pairs_)).iterations;
      magnetic_.accumulate_forces(p_, box_, std::span<const index_pair>(magnetic_pairs_));
    }
    struct {
      double ratio;
      int id;
    } mine{double(std::max(stats.max_overlap_ratio, wall_stats.max_overlap_ratio)), 0}, worst{};
    mine.id =
        int(id_.empty()
                ? 0
                : id_[stats.max_overlap_ratio >= wall_stats.max_overlap_ratio ? stats.worst_particle
                                                                              : wall_stats.worst_particle]);
    detail::mpi_check(MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_),
                      "MPI_Allreduce (overlap)");
    max_overlap_ratio_ = real(worst.ratio);
    worst_particle_ = std::size_t(worst.id);
  }

  void check_overlap(real dt) const {
    if (prm_.max_overlap > real(0) && max_overlap_ratio_ > prm_.max_overlap) {
      throw instability_error("mrfluid: blow-up at step " + std::to_string(steps_) + ": particle " +
                                  std::to_string(worst_particle_) + " overlaps by " +
                                  detail::to_text(max_overlap_ratio_) + " of the smaller radius (limit " +
                                  detail::to_text(prm_.max_overlap) + "); dt = " + detail::to_text(dt) +
                                  ", critical dt = " + detail::to_text(critical_time_step()),
                              steps_);
    }
  }

  // dem_system's checks (the same limits), decided on every rank from the reduced values.
  void check_energy(real dt) const {
    const real ke = kinetic_energy();
    if (!std::isfinite(ke)) {
      unsigned long long mine = std::numeric_limits<unsigned long long>::max(), first = 0;
      for (const std::uint32_t i : owned_)
        if (!(p_.velocity[i].allFinite() && p_.position[i].allFinite()))
          mine = std::min<unsigned long long>(mine, id_[i]);
      detail::mpi_check(MPI_Allreduce(&mine, &first, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm_),
                        "MPI_Allreduce");
      throw instability_error("mrfluid: non-finite kinetic energy at step " + std::to_string(steps_) +
                                  " (first non-finite particle: " + std::to_string(first) + ")",
                              steps_);
    }
    if (prm_.max_overlap > real(0)) {
      struct {
        double v2;
        int id;
      } mine{0.0, 0}, fastest{};
      for (const std::uint32_t i : owned_) {
        const double v2 = double(p_.velocity[i].squaredNorm());
        if (v2 > mine.v2) mine = {v2, int(id_[i])};
      }
      detail::mpi_check(MPI_Allreduce(&mine, &fastest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_),
                        "MPI_Allreduce");
      const real moved = real(std::sqrt(fastest.v2)) * dt / r_min_;
      if (moved > real(0.25)) {  // dem_system's max_move_per_step
        throw instability_error("mrfluid: blow-up at step " + std::to_string(steps_) + ": particle " +
                                    std::to_string(fastest.id) + " moves " + detail::to_text(moved) +
                                    " of the smallest radius in one step (limit 0.25)",
                                steps_);
      }
    }
    if (reference_energy_ > real(0) && ke > prm_.energy_growth_limit * reference_energy_) {
      throw instability_error("mrfluid: blow-up at step " + std::to_string(steps_) + ": kinetic energy " +
                                  detail::to_text(ke) + " exceeds " +
                                  detail::to_text(prm_.energy_growth_limit) + " times the reference energy " +
                                  detail::to_text(reference_energy_),
                              steps_);
    }
  }

  // ---- reductions and gathers --------------------------------------------------------------------
  [[nodiscard]] real sum(real mine) const {
    double m = double(mine), all = 0;
    detail::mpi_check(MPI_Allreduce(&m, &all, 1, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return real(all);
  }
  static real angular_square(const typename particles_type::angular_vector& w) {
    if constexpr (Dim == 2) {
      return w * w;
    } else {
      return w.squaredNorm();
    }
  }
  [[nodiscard]] std::vector<double> all_gather(const std::vector<double>& mine) const {
    int count = int(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    detail::mpi_check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_), "MPI_Allgather");
    std::partial_sum(counts.begin(), counts.end() - 1, displs.begin() + 1);
    std::vector<double> all(std::size_t(displs.back() + counts.back()));
    detail::mpi_check(MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                                     MPI_DOUBLE, comm_),
                      "MPI_Allgatherv");
    return all;
  }
  // Rank 0: the owned particles of all ranks in global order (with `reference`, at their positions
  // of the last rebuild).
  [[nodiscard]] particles_type gather(bool reference) const {
    std::vector<double> mine;
    for (const std::uint32_t i : owned_) pack(i, mine, reference);
    int count = int(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), displs(static_cast<std::size_t>(size_));
    detail::mpi_check(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_), "MPI_Gather");
    if (rank_ == 0) std::partial_sum(counts.begin(), counts.end() - 1, displs.begin() + 1);
    std::vector<double> all(rank_ == 0 ? std::size_t(displs.back() + counts.back()) : 0);
    detail::mpi_check(MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                                  MPI_DOUBLE, 0, comm_),
                      "MPI_Gatherv");
    particles_type p, sorted;
    std::vector<std::uint64_t> ids;
    if (rank_ == 0) {
      hydrodynamic_loads<Dim, real> held;  // the carried loads travel with the records; not kept
      unpack(all, p, ids, &held);
      std::vector<std::uint32_t> order(ids.size());
      for (std::size_t k = 0; k < ids.size(); ++k) order[std::size_t(ids[k])] = std::uint32_t(k);
      select_into(p, order, sorted);
    }
    return sorted;
  }

  struct wall_touch {
    std::size_t wall;
    std::uint64_t id;
    vector force;  ///< on the particle
  };

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  box_type box_;
  std::vector<wall_type> walls_;
  Law pair_law_, wall_law_;
  [[no_unique_address]] integrator_type integrator_;
  // What distributed_jacobi needs of this system (mpi/distributed_jacobi.hpp).
  struct moment_exchange {
    distributed_dem* dem = nullptr;
    [[nodiscard]] std::span<const std::uint32_t> owned() const noexcept { return dem->owned_; }
    void ghosts(std::span<vector> m) const { dem->forward(m); }
    template <std::size_t N>
    void sum(std::array<double, N>& values) const {
      detail::mpi_check(MPI_Allreduce(MPI_IN_PLACE, values.data(), int(N), MPI_DOUBLE, MPI_SUM, dem->comm_),
                        "MPI_Allreduce (dipole solve)");
    }
    [[nodiscard]] std::size_t count() const noexcept { return dem->n_global_; }
  };
  using model_type = typename detail::distributed_magnetism<Magnetic, moment_exchange>::type;
  [[no_unique_address]] model_type magnetic_;
  params prm_;
  real r_max_{}, m_min_{}, r_min_{}, skin_{}, range_{}, contact_range_{};
  std::size_t n_global_ = 0;
  block_split<Dim> split_{};
  std::array<real, Dim> width_{};
  std::vector<int> neighbours_;
  particles_type p_;
  std::vector<std::uint64_t> id_;
  std::vector<std::uint8_t> owned_flag_;
  std::vector<std::uint32_t> owned_;
  std::vector<vector> reference_;
  cell_list<Dim, real> cells_;
  std::vector<index_pair> all_pairs_, pairs_, magnetic_pairs_;
  std::vector<std::vector<std::uint32_t>> send_, recv_;
  std::vector<std::vector<double>> rebuild_out_, rebuild_in_;        ///< rebuild's records
  std::vector<std::vector<std::uint64_t>> sent_ids_, received_ids_;  ///< rebuild's ghost ids
  std::vector<std::vector<double>> ghost_out_, ghost_in_;
  mutable std::vector<MPI_Request> requests_;
  std::vector<wall_touch> touches_;
  // rebuild's work space, kept so that its arrays keep their capacity
  std::vector<std::uint32_t> scratch_;
  std::vector<std::size_t> runs_;  ///< the starts of the sorted runs sort_by_index merges
  particles_type staging_;
  std::vector<std::uint64_t> staged_id_;
  std::vector<std::uint8_t> staged_flag_;
  std::size_t wall_contacts_ = 0, worst_particle_ = 0, rebuilds_ = 0, steps_ = 0;
  real max_overlap_ratio_ = 0, time_ = 0, reference_energy_ = 0;
  long long magnetic_iterations_ = 0;
  hydrodynamic_loads<Dim, real> held_, staged_held_;  ///< carried loads (carry_loads)
  bool carry_ = false;
  bool forces_ready_ = false;
  bool walls_loaded_ = false;  ///< walls_' forces are a checkpoint's (load), not this rank's part
};

}  // namespace mrfluid
