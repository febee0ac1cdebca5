// mrfluid::distributed_fluid: the lattice Boltzmann fluid of lbm/fluid.hpp split into blocks over
// MPI ranks (Open MPI; issue 19, first part: the fluid). Needs <mpi.h>: link mrfluid::mpi.
//
//   MPI_Init(&argc, &argv);
//   mrfluid::distributed_fluid<mrfluid::D2Q9> fluid(MPI_COMM_WORLD, params);  // lattice_fluid's params
//   fluid.initialize([](const auto& x) { return mrfluid::node_state<2, double>{1.0, {0.0, 0.0}}; });
//   fluid.run(1000);
//   std::vector<double> f = fluid.gather_populations();  // on rank 0: the whole lattice
//
// The global lattice, its walls, body force, tau and collision are those of lattice_fluid's params;
// every rank builds the fluid with the same params (a collective constructor). block_split picks
// the rank grid (the smallest halo) unless one is given. Each rank holds its block with one layer
// of ghost nodes around it and steps it with the two-lattice pull scheme. A step posts, for every
// neighbour block a lattice direction reaches (D2Q9: 8, faces and corners; D3Q19: 18, faces and
// edges, its corners carry no direction), the post-collision populations that its next pull takes
// from this block (only the directions that cross: 3 of 9 for a D2Q9 face, 5 of 19 for a D3Q19
// face, 1 for an edge), non-blocking; sweeps the interior nodes, which pull no ghost, while they
// travel; waits, fills the ghosts and sweeps the block's shell. When x is not split (block_split
// leaves it whole unless its faces are the smallest) the x faces wrap onto the block itself: they
// are copied in place, and the interior pass takes whole rows (a pass over the rows' two end nodes
// alone costs ~40 % of a 3D step in cache misses; it is only made when x is split). Periodic axes wrap
// through the Cartesian communicator (a rank alone along an axis sends to itself); walls are on the blocks at
// the ends of their axis, half-way bounce-back with lattice_fluid's moving-wall correction. Inside a
// rank the rows go on threads (core/parallel.hpp; MPI is called from the main thread only, so
// MPI_THREAD_FUNNELED is enough).
//
// Same bits as lattice_fluid: every node is collided by the same code (moments, Guo velocity, the
// policy's collide) from the same incoming populations, so after any number of steps the
// populations equal a serial two-lattice lattice_fluid's bit for bit for any rank and thread
// count; the tests compare them on 1-4 ranks and with threads. What is summed over ranks is not
// (MPI_Allreduce's order): the wall forces and the total mass agree with the serial sums to round-off.
//
// Stability: every params::check_interval steps each rank checks its nodes' densities; the ranks
// agree on the first bad node of the whole lattice (lowest global index, the serial check's) and
// every rank throws the same instability_error, so no rank is left waiting in a halo exchange.
//
// Checkpoints: each rank writes its block, rank 0 an index; a restart reads them with any rank count
// (save/load below).
//
// A node field (step(field): e.g. the coverage map of the particles a block's nodes see) is the
// block's own, indexed by the block's nodes; distributed_coupled_stepper builds it.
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
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/io/checkpoint.hpp"
#include "mrfluid/lattice/unroll.hpp"
#include "mrfluid/lbm/bgk.hpp"
#include "mrfluid/lbm/boundaries.hpp"
#include "mrfluid/lbm/equilibrium.hpp"
#include "mrfluid/lbm/fluid.hpp"
#include "mrfluid/lbm/macroscopic.hpp"
#include "mrfluid/lbm/node_collision.hpp"
#include "mrfluid/lbm/populations.hpp"
#include "mrfluid/mpi/block_split.hpp"
#include "mrfluid/mpi/collective.hpp"

namespace mrfluid {

template <class L, class Collision = bgk, class Real = double>
class distributed_fluid {
  static_assert(CollisionModel<Collision, L, Real>,
                "mrfluid::distributed_fluid: the collision type does not satisfy mrfluid::CollisionModel");

 public:
  static constexpr int d = L::d;  ///< as lattice_fluid::d
  using real = Real;
  static constexpr std::size_t D = static_cast<std::size_t>(L::d);
  static constexpr std::size_t Q = static_cast<std::size_t>(L::q);
  using params = fluid_params<L::d, Real>;
  using vector = std::array<Real, D>;
  using coordinates = std::array<std::size_t, D>;
  using state = node_state<L::d, Real>;

  /// Collective over `comm`. ranks: the rank grid, or all zero for block_split::best.
  distributed_fluid(MPI_Comm comm, const params& p, Collision collision = Collision{}, coordinates ranks = {})
      : p_(lattice_fluid<L, Collision, Real>::checked(p)),
        omega_(Real(1) / p.tau),
        collision_(std::move(collision)) {
    int size = 0;
    detail::mpi_check(MPI_Comm_size(comm, &size), "MPI_Comm_size");
    const bool given = std::any_of(ranks.begin(), ranks.end(), [](std::size_t r) { return r != 0; });
    split_ = given ? block_split<L::d>::with_ranks(p_.extent, ranks)
                   : block_split<L::d>::best(p_.extent, std::size_t(size));
    require(split_.rank_count() == std::size_t(size), "ranks", split_.rank_count(),
            "the rank grid must hold exactly the communicator's " + std::to_string(size) + " ranks");
    std::array<int, D> dims{}, periods{};
    for (std::size_t a = 0; a < D; ++a)
      dims[a] = int(split_.ranks[a]), periods[a] = p_.boundary[a].walls ? 0 : 1;
    detail::mpi_check(MPI_Cart_create(comm, int(D), dims.data(), periods.data(), 0, &comm_),
                      "MPI_Cart_create");
    detail::mpi_check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    std::array<int, D> c{};
    detail::mpi_check(MPI_Cart_coords(comm_, rank_, int(D), c.data()), "MPI_Cart_coords");
    for (std::size_t a = 0; a < D; ++a) {
      coord_[a] = std::size_t(c[a]);
      n_[a] = split_.extent(a, coord_[a]);
      off_[a] = split_.offset(a, coord_[a]);
    }
    padded_ = {n_[0] + 2, n_[1] + 2, D == 3 ? n_[D - 1] + 2 : 1};
    const std::size_t nodes = padded_[0] * padded_[1] * padded_[2];
    a_ = population_storage<Real>(Q, nodes);
    b_ = population_storage<Real>(Q, nodes);
    delta_ = wall_corrections<L>(p_.boundary, p_.rho0);
    for (std::size_t a = 1; a < D; ++a) has_walls_ = has_walls_ || p_.boundary[a].walls;
    force_on_ = std::any_of(p_.body_force.begin(), p_.body_force.end(), [](Real v) { return v != Real(0); });
    if constexpr (requires { collision_.prepare(omega_); }) collision_.prepare(omega_);
    make_neighbours();
    initialize_uniform(p_.rho0, vector{});
  }
  distributed_fluid(const distributed_fluid&) = delete;
  distributed_fluid& operator=(const distributed_fluid&) = delete;
  ~distributed_fluid() {
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
  }

  // ---- set-up -------------------------------------------------------------------------------
  /// Collective: every node of each rank's block to equilibrium at fn(global coordinates); resets
  /// the clock. A bad density on any rank throws on every rank (invalid_parameter on its own).
  template <class Fn>
  void initialize(Fn&& fn) {
    std::exception_ptr error;
    try {
      for_each_node([&](std::size_t x, std::size_t y, std::size_t z) {
        coordinates g{};
        g[0] = off_[0] + x, g[1] = off_[1] + y;
        if constexpr (D == 3) g[2] = off_[2] + z;
        const state s = fn(g);
        require(s.rho > Real(0) && std::isfinite(s.rho), "initial density", s.rho,
                "must be positive and finite");
        const auto feq = equilibria<L>(s.rho, s.u);
        const std::size_t n = padded(x, y, z);
        for (std::size_t i = 0; i < Q; ++i) a_[i][n] = feq[i];
      });
    } catch (...) {
      error = std::current_exception();
    }
    agree_or_throw(error, "initialize");
    t_ = 0;
    wall_force_ = {};
  }
  void initialize_uniform(Real rho, const vector& u) {
    initialize([&](const coordinates&) { return state{rho, u}; });
  }

  // ---- time stepping (collective) -----------------------------------------------------------
  void step() {
    no_field none;
    advance(none);
  }
  /// One step with a node field of this block (concepts/collision.hpp; e.g. a solid_coverage built
  /// on the block's nodes, psm_exchange with a lattice_block): the collision sees
  /// field.cell(local node) in ctx.cell, local node x + nx (y + ny z) of the block (no ghosts).
  /// With the covered-runs hook (psm) the rows are split at field.runs(...), the nodes outside them
  /// collided by the policy's plain() collision, as lattice_fluid does (the same bits).
  template <class Field>
  void step(Field& nodes) {
    static_assert(NodeField<Field>,
                  "mrfluid::distributed_fluid::step(field): the field does not satisfy mrfluid::NodeField");
    static_assert(
        CollisionModelFor<Collision, L, Real, Field>,
        "mrfluid::distributed_fluid::step(field): the collision does not accept this field's cells");
    advance(nodes);
  }
  void run(std::size_t steps) {
    for (std::size_t s = 0; s < steps; ++s) step();
  }

  // ---- queries ------------------------------------------------------------------------------
  [[nodiscard]] MPI_Comm communicator() const noexcept { return comm_; }
  [[nodiscard]] int rank() const noexcept { return rank_; }
  [[nodiscard]] const block_split<L::d>& split() const noexcept { return split_; }
  /// This rank's block: its nodes along each axis and its first global node.
  [[nodiscard]] const coordinates& local_extent() const noexcept { return n_; }
  [[nodiscard]] const coordinates& local_offset() const noexcept { return off_; }
  [[nodiscard]] std::size_t steps_done() const noexcept { return t_; }
  [[nodiscard]] const params& parameters() const noexcept { return p_; }
  /// The whole lattice's extent, tau and lattice viscosity (lattice_fluid's; psm_exchange checks them).
  [[nodiscard]] const coordinates& extent() const noexcept { return p_.extent; }
  [[nodiscard]] Real tau() const noexcept { return p_.tau; }
  [[nodiscard]] Real viscosity() const noexcept { return Real(collision_.viscosity(p_.tau)); }

  /// Collective: the post-collision populations of the whole lattice on `root`, direction-major,
  /// node x + nx (y + ny z) (lattice_fluid::save's "populations" layout with two_lattice); empty on
  /// the other ranks.
  [[nodiscard]] std::vector<Real> gather_populations(int root = 0) const {
    const std::vector<Real> mine = block_populations();
    int size = 0;
    MPI_Comm_size(comm_, &size);
    std::vector<int> counts, displs;
    std::vector<Real> all;
    if (rank_ == root) {
      counts.resize(std::size_t(size));
      displs.resize(std::size_t(size));
      int total = 0;
      for (int r = 0; r < size; ++r) {
        counts[std::size_t(r)] = int(Q * block_nodes(r));
        displs[std::size_t(r)] = total;
        total += counts[std::size_t(r)];
      }
      all.resize(std::size_t(total));
    }
    detail::mpi_check(MPI_Gatherv(mine.data(), int(mine.size()), detail::mpi_real<Real>(), all.data(),
                                  counts.data(), displs.data(), detail::mpi_real<Real>(), root, comm_),
                      "MPI_Gatherv");
    if (rank_ != root) return {};
    std::size_t global = 1;
    for (std::size_t a = 0; a < D; ++a) global *= p_.extent[a];
    std::vector<Real> out(Q * global);
    for (int r = 0; r < size; ++r) {
      coordinates ext{}, off{};
      block_of(r, ext, off);
      const std::size_t nz = D == 3 ? ext[D - 1] : 1;
      std::size_t m = std::size_t(displs[std::size_t(r)]);
      for (std::size_t i = 0; i < Q; ++i)
        for (std::size_t z = 0; z < nz; ++z)
          for (std::size_t y = 0; y < ext[1]; ++y)
            for (std::size_t x = 0; x < ext[0]; ++x) {
              const std::size_t gz = D == 3 ? off[D - 1] + z : 0;
              const std::size_t n = off[0] + x + p_.extent[0] * (off[1] + y + p_.extent[1] * gz);
              out[i * global + n] = all[m++];
            }
    }
    return out;
  }

  /// Collective: the total mass sum_x sum_i f_i of the whole lattice (each rank's sum in double,
  /// then MPI_Allreduce: equal to lattice_fluid::total_mass to round-off).
  [[nodiscard]] double total_mass() const {
    double m = 0;
    for (std::size_t i = 0; i < Q; ++i) {
      double s = 0;
      for_each_node(
          [&](std::size_t x, std::size_t y, std::size_t z) { s += double(a_[i][padded(x, y, z)]); });
      m += s;
    }
    double total = 0;
    detail::mpi_check(MPI_Allreduce(&m, &total, 1, MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    return total;
  }

  // ---- checkpoints (collective) -------------------------------------------------------------
  /// Writes the state: each rank its block into "<path>.block<rank>" (io/checkpoint.hpp's format:
  /// "steps", "real_bytes", "block_offset", "block_extent", "populations" (Q x the block's nodes,
  /// direction-major, x fastest), "wall_force"), all at once; then, once every block is written,
  /// rank 0 the index <path> ("extent", "steps", "blocks", and every block's "block_offsets" and
  /// "block_extents"). Each file is written whole or not at all (checkpoint_writer), and a load
  /// refuses blocks whose step differs from the index's, so an interrupted save never restarts
  /// from a mix. The parameters are not written: a restart builds the fluid from the same params.
  void save(const std::filesystem::path& path) const {
    int size = 0;
    MPI_Comm_size(comm_, &size);
    std::exception_ptr error;
    try {
      checkpoint_writer w;
      add_block_sections(w);
      w.write(block_path(path, rank_));
    } catch (...) {
      error = std::current_exception();
    }
    agree_or_throw(error, "save");
    std::vector<std::uint64_t> mine(2 * D), all(2 * D * std::size_t(size));
    for (std::size_t a = 0; a < D; ++a) mine[a] = off_[a], mine[D + a] = n_[a];
    detail::mpi_check(
        MPI_Gather(mine.data(), int(2 * D), MPI_UINT64_T, all.data(), int(2 * D), MPI_UINT64_T, 0, comm_),
        "MPI_Gather (checkpoint index)");
    try {
      if (rank_ == 0) {
        checkpoint_writer w;
        std::vector<std::uint64_t> ext(D), offsets, extents;
        for (std::size_t a = 0; a < D; ++a) ext[a] = p_.extent[a];
        for (std::size_t r = 0; r < std::size_t(size); ++r)
          for (std::size_t a = 0; a < D; ++a)
            offsets.push_back(all[r * 2 * D + a]), extents.push_back(all[r * 2 * D + D + a]);
        w.add("extent", ext);
        w.add_scalar("steps", static_cast<std::uint64_t>(t_));
        w.add_scalar("blocks", static_cast<std::uint64_t>(size));
        w.add("block_offsets", offsets);
        w.add("block_extents", extents);
        w.write(path);
      }
    } catch (...) {
      error = std::current_exception();
    }
    agree_or_throw(error, "save");
  }

  /// Restores a state written by save() with any number of ranks (each rank reads the blocks that
  /// overlap its own). Everything is read and checked first (extent, floating-point type, every
  /// block's step, finite populations); a refused load throws on every rank and changes nothing.
  void load(const std::filesystem::path& path) {
    std::exception_ptr error;
    std::vector<Real> pop(Q * local_nodes());
    std::vector<double> wf(2 * D * D);
    std::uint64_t steps = 0;
    try {
      const checkpoint_reader index(path);
      std::vector<std::uint64_t> ext(D);
      index.read("extent", std::span<std::uint64_t>(ext));
      for (std::size_t a = 0; a < D; ++a)
        require(ext[a] == p_.extent[a], "checkpoint extent", ext[a],
                "the checkpoint was written for another extent");
      steps = index.scalar<std::uint64_t>("steps");
      const auto blocks = index.scalar<std::uint64_t>("blocks");
      std::vector<std::uint64_t> offsets(D * blocks), extents(D * blocks);
      index.read("block_offsets", std::span<std::uint64_t>(offsets));
      index.read("block_extents", std::span<std::uint64_t>(extents));
      std::size_t covered = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        std::array<std::size_t, D> lo{}, hi{};  // the overlap with this rank's block, global
        bool overlaps = true;
        for (std::size_t a = 0; a < D; ++a) {
          lo[a] = std::max<std::size_t>(off_[a], offsets[b * D + a]);
          hi[a] = std::min<std::size_t>(off_[a] + n_[a], offsets[b * D + a] + extents[b * D + a]);
          overlaps = overlaps && lo[a] < hi[a];
        }
        if (!overlaps && b != 0) continue;  // block 0 is read by every rank for the wall forces
        const checkpoint_reader r(block_path(path, int(b)));
        const auto bytes = r.scalar<std::uint64_t>("real_bytes");
        require(bytes == sizeof(Real), "checkpoint real_bytes", bytes,
                "the checkpoint was written with another floating-point type");
        const auto block_steps = r.scalar<std::uint64_t>("steps");
        require(block_steps == steps, "checkpoint block " + std::to_string(b) + " steps", block_steps,
                "differs from the index's " + std::to_string(steps) + " (an interrupted save)");
        if (b == 0) r.read("wall_force", std::span<double>(wf));
        if (!overlaps) continue;
        std::array<std::size_t, D> boff{}, bext{};
        for (std::size_t a = 0; a < D; ++a) boff[a] = offsets[b * D + a], bext[a] = extents[b * D + a];
        const std::size_t bnodes = bext[0] * bext[1] * (D == 3 ? bext[D - 1] : 1);
        std::vector<Real> theirs(Q * bnodes);
        r.read("populations", std::span<Real>(theirs));
        const std::size_t z0 = D == 3 ? lo[D - 1] : 0, z1 = D == 3 ? hi[D - 1] : 1;
        for (std::size_t i = 0; i < Q; ++i)
          for (std::size_t z = z0; z < z1; ++z)
            for (std::size_t y = lo[1]; y < hi[1]; ++y)
              for (std::size_t x = lo[0]; x < hi[0]; ++x) {
                const std::size_t bz = D == 3 ? z - boff[D - 1] : 0, mz = D == 3 ? z - off_[D - 1] : 0;
                const Real v = theirs[i * bnodes + (x - boff[0]) + bext[0] * ((y - boff[1]) + bext[1] * bz)];
                if (!std::isfinite(v))
                  throw_invalid("checkpoint block " + std::to_string(b) + " populations", v,
                                "must be finite");
                pop[i * local_nodes() + (x - off_[0]) + n_[0] * ((y - off_[1]) + n_[1] * mz)] = v;
                ++covered;
              }
      }
      require(covered == Q * local_nodes(), "checkpoint blocks", blocks,
              "do not cover this rank's block (the index's block table is inconsistent)");
    } catch (...) {
      error = std::current_exception();
    }
    agree_or_throw(error, "load");
    std::size_t k = 0;
    for (std::size_t i = 0; i < Q; ++i)
      for_each_node([&](std::size_t x, std::size_t y, std::size_t z) { a_[i][padded(x, y, z)] = pop[k++]; });
    for (std::size_t f = 0; f < 2 * D; ++f)
      for (std::size_t a = 0; a < D; ++a) wall_force_[f][a] = wf[f * D + a];
    t_ = static_cast<std::size_t>(steps);
  }

  /// The force the fluid exerted on the wall at the low (side 0) or high (side 1) end of `axis`
  /// in the last step, momentum exchange over the whole wall (the same on every rank).
  [[nodiscard]] std::array<double, D> wall_force(std::size_t axis, std::size_t side) const {
    require(axis >= 1 && axis < D && p_.boundary[axis].walls, "axis", axis, "this axis has no walls");
    require(side <= 1, "side", side, "0 (lower wall) or 1 (upper wall)");
    return wall_force_[2 * axis + side];
  }

 private:
  struct no_field {};
  template <class Field>
  void advance(Field& nodes) {
    // the interior needs no ghost: it is swept while the faces travel
    start_exchange();
    if (x_whole()) wrap_x();
    sweep(false, nodes);
    finish_exchange();
    sweep(true, nodes);
    std::swap(a_, b_);
    ++t_;
    if (has_walls_) measure_wall_forces();
    if (p_.check_interval != 0 && t_ % p_.check_interval == 0) check_stability();
  }

  [[nodiscard]] std::size_t padded(std::ptrdiff_t x, std::ptrdiff_t y, std::ptrdiff_t z) const noexcept {
    const std::ptrdiff_t zz = D == 3 ? z + 1 : 0;
    return std::size_t((x + 1) + std::ptrdiff_t(padded_[0]) * ((y + 1) + std::ptrdiff_t(padded_[1]) * zz));
  }
  /// This block's post-collision populations, direction-major, x fastest (no ghosts).
  [[nodiscard]] std::vector<Real> block_populations() const {
    std::vector<Real> pop(Q * local_nodes());
    std::size_t k = 0;
    for (std::size_t i = 0; i < Q; ++i)
      for_each_node([&](std::size_t x, std::size_t y, std::size_t z) { pop[k++] = a_[i][padded(x, y, z)]; });
    return pop;
  }
  [[nodiscard]] std::size_t local_nodes() const noexcept { return n_[0] * n_[1] * (D == 3 ? n_[D - 1] : 1); }
  template <class F>
  void for_each_node(F&& f) const {
    const std::size_t nz = D == 3 ? n_[D - 1] : 1;
    for (std::size_t z = 0; z < nz; ++z)
      for (std::size_t y = 0; y < n_[1]; ++y)
        for (std::size_t x = 0; x < n_[0]; ++x) f(x, y, z);
  }
  /// The block (extent, offset) of rank r.
  void block_of(int r, coordinates& ext, coordinates& off) const {
    std::array<int, D> c{};
    detail::mpi_check(MPI_Cart_coords(comm_, r, int(D), c.data()), "MPI_Cart_coords");
    for (std::size_t a = 0; a < D; ++a) {
      ext[a] = split_.extent(a, std::size_t(c[a]));
      off[a] = split_.offset(a, std::size_t(c[a]));
    }
  }
  [[nodiscard]] std::size_t block_nodes(int r) const {
    coordinates ext{}, off{};
    block_of(r, ext, off);
    return ext[0] * ext[1] * (D == 3 ? ext[D - 1] : 1);
  }

  [[nodiscard]] static std::filesystem::path block_path(const std::filesystem::path& path, int rank) {
    return path.string() + ".block" + std::to_string(rank);
  }
  template <class Writer>
  void add_block_sections(Writer& w) const {
    std::vector<std::uint64_t> off(D), ext(D);
    for (std::size_t a = 0; a < D; ++a) off[a] = off_[a], ext[a] = n_[a];
    w.add_scalar("steps", static_cast<std::uint64_t>(t_));
    w.add_scalar("real_bytes", static_cast<std::uint64_t>(sizeof(Real)));
    w.add("block_offset", off);
    w.add("block_extent", ext);
    w.add("populations", block_populations());
    std::vector<double> wf;
    for (const auto& face : wall_force_) wf.insert(wf.end(), face.begin(), face.end());
    w.add("wall_force", wf);
  }
  /// Collective (mpi/collective.hpp): every rank throws when any failed.
  void agree_or_throw(const std::exception_ptr& error, const char* what) const {
    detail::agree_or_throw(comm_, error, "distributed_fluid", what);
  }

  // ---- halo exchange ------------------------------------------------------------------------
  /// A neighbour block at offset o (each component -1, 0, +1, not all 0) and what it is sent: the
  /// directions i with c_i,a = o_a wherever o_a != 0 (the ones whose next pull crosses into it).
  struct neighbour {
    std::array<int, D> offset{};
    int rank = MPI_PROC_NULL;  ///< MPI_PROC_NULL beyond a wall
    int from = MPI_PROC_NULL;  ///< the block at -offset, whose message this one receives
    int tag = 0;
    std::vector<std::size_t> directions;
    std::vector<Real> send, recv;  ///< sized once: no allocation in a step
  };

  /// Every neighbour offset that some direction crosses (D2Q9: 8; D3Q19: 6 faces and 12 edges, its
  /// corners carry no direction), with its rank and buffers.
  void make_neighbours() {
    std::array<int, D> o{};
    const std::size_t offsets = D == 2 ? 9 : 27;
    for (std::size_t code = 0; code < offsets; ++code) {
      std::size_t rest = code;
      bool zero = true;
      for (std::size_t a = 0; a < D; ++a) {
        o[a] = int(rest % 3) - 1;
        rest /= 3;
        zero = zero && o[a] == 0;
      }
      if (zero) continue;
      neighbour nb;
      nb.offset = o;
      nb.tag = int(code);
      for (std::size_t i = 0; i < Q; ++i) {
        bool crosses = true;
        for (std::size_t a = 0; a < D; ++a) crosses = crosses && (o[a] == 0 || L::c[i][a] == o[a]);
        if (crosses) nb.directions.push_back(i);
      }
      if (nb.directions.empty()) continue;
      // x not split: the x faces wrap onto the block itself, copied in place (wrap_x) instead
      bool pure_x = o[0] != 0;
      for (std::size_t a = 1; a < D; ++a) pure_x = pure_x && o[a] == 0;
      if (pure_x && x_whole()) continue;
      std::array<int, D> c{};
      bool beyond_wall = false;
      for (std::size_t a = 0; a < D; ++a) {
        const int k = int(coord_[a]) + o[a], dims = int(split_.ranks[a]);
        if (k < 0 || k >= dims) {
          if (p_.boundary[a].walls) beyond_wall = true;
          c[a] = (k + dims) % dims;
        } else {
          c[a] = k;
        }
      }
      if (!beyond_wall) detail::mpi_check(MPI_Cart_rank(comm_, c.data(), &nb.rank), "MPI_Cart_rank");
      const std::size_t count = nb.directions.size() * region_nodes(o);
      nb.send.resize(count);
      nb.recv.resize(count);
      neighbours_.push_back(std::move(nb));
    }
    for (neighbour& nb : neighbours_) {  // the sets of offsets and of their opposites are the same
      std::array<int, D> back{};
      for (std::size_t a = 0; a < D; ++a) back[a] = -nb.offset[a];
      nb.from = rank_at(back);
    }
    requests_.resize(2 * neighbours_.size());
  }

  /// The range along axis a of the layer sent towards offset component oa (ghost: false) or of the
  /// ghosts filled from the neighbour that sent with it (ghost: true).
  [[nodiscard]] std::array<std::ptrdiff_t, 2> region_range(std::size_t a, int oa, bool ghost) const noexcept {
    if (a >= D) return {0, 1};
    const auto n = std::ptrdiff_t(n_[a]);
    if (oa == 0) return {0, n};
    const std::ptrdiff_t layer = ghost ? (oa > 0 ? -1 : n) : (oa > 0 ? n - 1 : 0);
    return {layer, layer + 1};
  }
  [[nodiscard]] std::size_t region_nodes(const std::array<int, D>& o) const noexcept {
    std::size_t k = 1;
    for (std::size_t a = 0; a < D; ++a) k *= o[a] == 0 ? n_[a] : 1;
    return k;
  }
  template <class F>
  void for_each_region_node(const std::array<int, D>& o, bool ghost, F&& f) const {
    const auto r0 = region_range(0, o[0], ghost), r1 = region_range(1, o[1], ghost);
    const auto r2 = region_range(2, D == 3 ? o[D - 1] : 0, ghost);
    for (std::ptrdiff_t z = r2[0]; z < r2[1]; ++z)
      for (std::ptrdiff_t y = r1[0]; y < r1[1]; ++y)
        for (std::ptrdiff_t x = r0[0]; x < r0[1]; ++x) f(padded(x, y, z));
  }

  /// Posts every receive and send of the post-collision populations the neighbours will pull.
  void start_exchange() {
    std::size_t r = 0;
    for (neighbour& nb : neighbours_) {
      // from the block at -offset, which sent with this offset's tag
      detail::mpi_check(MPI_Irecv(nb.recv.data(), int(nb.recv.size()), detail::mpi_real<Real>(), nb.from,
                                  nb.tag, comm_, &requests_[r++]),
                        "MPI_Irecv (halo)");
    }
    for (neighbour& nb : neighbours_) {
      std::size_t k = 0;
      for (const std::size_t i : nb.directions) {
        const Real* src = a_[i];
        for_each_region_node(nb.offset, false, [&](std::size_t n) { nb.send[k++] = src[n]; });
      }
      detail::mpi_check(MPI_Isend(nb.send.data(), int(nb.send.size()), detail::mpi_real<Real>(), nb.rank,
                                  nb.tag, comm_, &requests_[r++]),
                        "MPI_Isend (halo)");
    }
  }
  /// Waits for the exchange and fills the ghosts.
  void finish_exchange() {
    detail::mpi_check(MPI_Waitall(int(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE),
                      "MPI_Waitall");
    for (neighbour& nb : neighbours_) {
      if (nb.from == MPI_PROC_NULL) continue;  // a wall: its links bounce back, no ghost is read
      std::size_t k = 0;
      for (const std::size_t i : nb.directions) {
        Real* dst = a_[i];
        for_each_region_node(nb.offset, true, [&](std::size_t n) { dst[n] = nb.recv[k++]; });
      }
    }
  }
  /// The rank of the neighbour at offset o (MPI_PROC_NULL beyond a wall); set-up only.
  [[nodiscard]] int rank_at(const std::array<int, D>& o) const noexcept {
    for (const neighbour& nb : neighbours_)
      if (nb.offset == o) return nb.rank;
    return MPI_PROC_NULL;  // an offset no direction crosses: nothing is sent either way
  }

  // ---- the sweep ----------------------------------------------------------------------------
  /// The wall face the link from local row (y, z) along -c_i crosses (2 axis + side), or -1: the
  /// first walled axis crossed wins, as in lattice_fluid.
  [[nodiscard]] int incoming_wall(std::size_t y, std::size_t z, std::size_t i) const noexcept {
    const std::array<std::size_t, 3> local{0, y, z};
    for (std::size_t a = 1; a < D; ++a) {
      if (!p_.boundary[a].walls) continue;
      const std::ptrdiff_t g = std::ptrdiff_t(off_[a] + local[a]) - L::c[i][a];
      if (g < 0) return int(2 * a);
      if (g >= std::ptrdiff_t(p_.extent[a])) return int(2 * a + 1);
    }
    return -1;
  }

  /// Whether the x axis is not split (one block along x): its faces are the block's own.
  [[nodiscard]] bool x_whole() const noexcept { return split_.ranks[0] == 1; }

  /// x not split: the x ghosts of the block's own rows are the periodic images of its other end
  /// (the ghosts of the ghost rows, edges and corners, come with the neighbours' messages).
  void wrap_x() {
    const auto nx = std::ptrdiff_t(n_[0]);
    const std::size_t nz = D == 3 ? n_[D - 1] : 1;
    for (std::size_t i = 0; i < Q; ++i) {
      const int cx = L::c[i][0];
      if (cx == 0) continue;
      Real* f = a_[i];
      for (std::size_t z = 0; z < nz; ++z)
        for (std::size_t y = 0; y < n_[1]; ++y) {
          const std::size_t row = padded(0, std::ptrdiff_t(y), std::ptrdiff_t(z));
          if (cx > 0) {
            f[row - 1] = f[row + std::size_t(nx) - 1];  // pulled at x = 0 from x = -1
          } else {
            f[row + std::size_t(nx)] = f[row];  // pulled at x = nx - 1 from x = nx
          }
        }
    }
  }

  /// Whether row (y, z) touches a face of the block (its nodes pull ghosts or bounce everywhere).
  [[nodiscard]] bool shell_row(std::size_t y, std::size_t z) const noexcept {
    const bool edge_y = y == 0 || y + 1 == n_[1];
    if constexpr (D == 3) return edge_y || z == 0 || z + 1 == n_[D - 1];
    return edge_y;
  }

  /// The interior (shell: false: nodes whose pulls stay inside the block) or the shell (the rest)
  /// of the block, rows on threads (any split gives the same bits: every node is its own).
  template <class Field>
  void sweep(bool shell, Field& nodes) {
    const std::size_t nz = D == 3 ? n_[D - 1] : 1, rows = n_[1] * nz;
    parallel_for(
        rows,
        [&](std::size_t first, std::size_t last) {
          for (std::size_t r = first; r < last; ++r) {
            const std::size_t y = r % n_[1], z = r / n_[1];
            const auto nx = std::ptrdiff_t(n_[0]);
            if (x_whole()) {  // whole rows: their x ghosts are filled before the interior pass
              if (shell_row(y, z) == shell) sweep_row(y, z, {0, nx}, {0, 0}, nodes);
            } else if (shell_row(y, z) == shell) {
              if (shell) {
                sweep_row(y, z, {0, nx}, {0, 0}, nodes);
              } else if (nx > 2) {
                sweep_row(y, z, {1, nx - 1}, {0, 0}, nodes);
              }
            } else if (shell) {  // an interior row: its two end nodes are on x faces (one plan for both)
              sweep_row(y, z, {0, 1}, {nx > 1 ? nx - 1 : 1, nx}, nodes);
            }
          }
        },
        std::max<std::size_t>(1, 4096 / n_[0]));
  }

  /// Nodes [first[0], first[1]) and [second[0], second[1]) of row (y, z): the row's addressing
  /// (bounced links point at the node's own opposite population), then the kernel on each range.
  using x_range = std::array<std::ptrdiff_t, 2>;
  template <class Field>
  void sweep_row(std::size_t y, std::size_t z, x_range first, x_range second, Field& nodes) {
    std::array<const Real*, Q> src{};
    std::array<Real*, Q> dst{};
    std::array<Real, Q> radd{};
    bool wall = false;
    const auto yy = std::ptrdiff_t(y), zz = std::ptrdiff_t(z);
    for (std::size_t i = 0; i < Q; ++i) {
      const int face = has_walls_ ? incoming_wall(y, z, i) : -1;
      const int cx = L::c[i][0];
      if (face >= 0) {  // bounced: f_i = f*_opp(i) at the node itself, plus the wall's correction
        src[i] = a_[std::size_t(L::opposite[i])] + padded(0, yy, zz) + cx;
        radd[i] = delta_[std::size_t(face)][i];
        wall = true;
      } else {
        const std::ptrdiff_t cz = D == 3 ? L::c[i][D - 1] : 0;
        src[i] = a_[i] + padded(0, yy - L::c[i][1], zz - cz);
      }
      dst[i] = b_[i] + padded(0, yy, zz);
    }
    const row_nodes at{off_[0] + p_.extent[0] * (off_[1] + y + p_.extent[1] * (D == 3 ? off_[D - 1] + z : 0)),
                       n_[0] * (y + n_[1] * z)};
    for (const x_range& r : {first, second}) {
      if (r[0] >= r[1]) continue;
      if (wall) {
        force_on_ ? run_row<true, true>(src, dst, radd, at, r[0], r[1], nodes)
                  : run_row<true, false>(src, dst, radd, at, r[0], r[1], nodes);
      } else {
        force_on_ ? run_row<false, true>(src, dst, radd, at, r[0], r[1], nodes)
                  : run_row<false, false>(src, dst, radd, at, r[0], r[1], nodes);
      }
    }
  }
  /// A row's first node: its global index (the collision's ctx.node) and its index in the block
  /// (the node field's).
  struct row_nodes {
    std::size_t global, local;
  };

  // flatten: moments, the collision policy and the direction lambdas inlined, the x loop vectorised.
  // With a node field and the covered-runs hook, the row is cut at the field's runs as in
  // lattice_fluid: plain stretches by the plain() collision, covered runs with field.cell(node).
  template <bool Wall, bool Force, class Field>
  [[gnu::flatten]] void run_row(const std::array<const Real*, Q>& src_in, const std::array<Real*, Q>& dst_in,
                                const std::array<Real, Q>& radd, row_nodes at, std::ptrdiff_t x0,
                                std::ptrdiff_t x1, Field& nodes) const {
    constexpr bool has_field = !std::is_same_v<Field, no_field>;
    constexpr bool split = has_field && SplitCollisionModel<Collision, L, Real>;
    const std::array<const Real*, Q> src = src_in;
    const std::array<Real*, Q> dst = dst_in;
    const vector force = p_.body_force;
    const Real omega = omega_;
    Collision coll = collision_;
    auto plain_coll = [&] {
      if constexpr (split) {
        return collision_.plain();
      } else {
        return collision_;
      }
    }();
    const auto span = [&](auto covered, std::ptrdiff_t begin, std::ptrdiff_t end) {
    // the two lattices never overlap: tell the vectoriser (as lattice_fluid's kernel does)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
      for (std::ptrdiff_t x = begin; x < end; ++x) {
        std::array<Real, Q> f;
        unroll<Q>([&](auto i) {
          constexpr int cx = L::c[i][0];
          f[i] = src[i][x - cx];
          if constexpr (Wall) f[i] += radd[i];
        });
        const std::size_t node = at.global + std::size_t(x);
        if constexpr (decltype(covered)::value) {
          collide_populations<Force, L>(coll, node, nodes.cell(at.local + std::size_t(x)), f, force, omega);
        } else {
          collide_populations<Force, L>(plain_coll, node, no_cell{}, f, force, omega);  // lattice_fluid's
        }
        unroll<Q>([&](auto i) { dst[i][x] = f[i]; });
      }
    };
    using plain_t = std::false_type;
    using covered_t = std::bool_constant<has_field>;
    if constexpr (split) {
      std::ptrdiff_t x = x0;
      const auto off = std::ptrdiff_t(at.local);
      for (const node_run& r : nodes.runs(at.local + std::size_t(x0), std::size_t(x1 - x0))) {
        const std::ptrdiff_t lo = std::max(std::ptrdiff_t(r.lo) - off, x);
        const std::ptrdiff_t hi = std::min(std::ptrdiff_t(r.hi) - off, x1);
        if (lo >= hi) continue;
        span(plain_t{}, x, lo);
        span(covered_t{}, lo, hi);
        x = hi;
      }
      span(plain_t{}, x, x1);
    } else {
      span(covered_t{}, x0, x1);
    }
  }

  // ---- wall forces and the stability check --------------------------------------------------
  /// lattice_fluid::measure_wall_forces (pull scheme) over this rank's wall rows; the per-direction
  /// sums and link counts are then added over the ranks before the force is formed.
  void measure_wall_forces() {
    wall_force_ = {};
    const std::size_t nz = D == 3 ? n_[D - 1] : 1;
    for (std::size_t a = 1; a < D; ++a) {
      if (!p_.boundary[a].walls) continue;
      for (std::size_t side = 0; side < 2; ++side) {
        const std::size_t face = 2 * a + side;
        std::array<double, 2 * Q> sums{};  // per direction: the sum over the face's links, their count
        const bool on_face = side == 0 ? coord_[a] == 0 : coord_[a] + 1 == split_.ranks[a];
        const auto outgoing = [&](std::size_t k) { return L::c[k][a] == (side == 0 ? -1 : 1); };
        if (on_face) {
          const std::size_t fixed = side == 0 ? 0 : n_[a] - 1;
          for (std::size_t k = 0; k < Q; ++k) {
            if (!outgoing(k)) continue;
            const std::size_t o = std::size_t(L::opposite[k]);
            const std::size_t rows = a == 1 ? nz : n_[1];
            for (std::size_t s = 0; s < rows; ++s) {
              const std::size_t y = a == 1 ? fixed : s, z = a == 1 ? s : fixed;
              // the link along +c_k leaves through this face: the incoming link of direction o
              if (incoming_wall(y, z, o) != int(face)) continue;
              const Real* row = a_[k] + padded(0, std::ptrdiff_t(y), std::ptrdiff_t(z));
              for (std::size_t x = 0; x < n_[0]; ++x) sums[k] += double(row[x]);
              sums[Q + k] += double(n_[0]);
            }
          }
        }
        std::array<double, 2 * Q> total{};
        detail::mpi_check(MPI_Allreduce(sums.data(), total.data(), int(2 * Q), MPI_DOUBLE, MPI_SUM, comm_),
                          "MPI_Allreduce (wall force)");
        std::array<double, D>& force = wall_force_[face];
        for (std::size_t k = 0; k < Q; ++k) {
          if (!outgoing(k)) continue;
          const double dlt = double(delta_[face][std::size_t(L::opposite[k])]);
          const double momentum = 2.0 * total[k] + dlt * total[Q + k];
          for (std::size_t b = 0; b < D; ++b) force[b] += double(L::c[k][b]) * momentum;
        }
      }
    }
  }

  /// Every rank throws the same instability_error for the lowest bad global node, or none does.
  void check_stability() const {
    const Real lo = p_.min_density_ratio * p_.rho0, hi = p_.max_density_ratio * p_.rho0;
    constexpr auto none = std::numeric_limits<unsigned long long>::max();
    unsigned long long first = none;
    double rho_first = 0;
    for_each_node([&](std::size_t x, std::size_t y, std::size_t z) {
      Real rho(0);
      for (std::size_t i = 0; i < Q; ++i) rho += a_[i][padded(x, y, z)];
      if (rho >= lo && rho <= hi) return;
      const std::size_t gz = D == 3 ? off_[D - 1] + z : 0;
      const auto n =
          static_cast<unsigned long long>(off_[0] + x + p_.extent[0] * (off_[1] + y + p_.extent[1] * gz));
      if (n < first) first = n, rho_first = double(rho);
    });
    unsigned long long global = none;
    detail::mpi_check(MPI_Allreduce(&first, &global, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm_),
                      "MPI_Allreduce (stability)");
    if (global == none) return;
    // the owner of that node tells the others its density
    std::array<int, D> c{};
    std::size_t rest = std::size_t(global);
    coordinates g{};
    for (std::size_t a = 0; a < D; ++a) {
      g[a] = a + 1 < D ? rest % p_.extent[a] : rest;
      rest /= a + 1 < D ? p_.extent[a] : 1;
      c[a] = int(split_.owner(a, g[a]));
    }
    int owner = 0;
    detail::mpi_check(MPI_Cart_rank(comm_, c.data(), &owner), "MPI_Cart_rank");
    detail::mpi_check(MPI_Bcast(&rho_first, 1, MPI_DOUBLE, owner, comm_), "MPI_Bcast (stability)");
    std::ostringstream os;
    os.precision(10);
    os << "mrfluid: distributed_fluid: density rho = " << rho_first << " at node (" << g[0] << ", " << g[1];
    if constexpr (D == 3) os << ", " << g[2];
    os << ") [index " << global << ", rank " << owner << "] left the allowed range [" << lo << ", " << hi
       << "] (min/max_density_ratio * rho0) at step " << t_
       << ": the run is unstable (tau too close to 1/2, or velocity or force too large)";
    throw instability_error(os.str(), t_);
  }

  params p_;
  Real omega_;
  [[no_unique_address]] Collision collision_;
  block_split<L::d> split_{};
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  coordinates coord_{}, n_{}, off_{};
  std::array<std::size_t, 3> padded_{};
  population_storage<Real> a_, b_;
  std::vector<neighbour> neighbours_;
  std::vector<MPI_Request> requests_;
  std::array<std::array<Real, Q>, 2 * D> delta_{};
  std::array<std::array<double, D>, 2 * D> wall_force_{};
  bool has_walls_ = false, force_on_ = false;
  std::size_t t_ = 0;
};

}  // namespace mrfluid
