// mrfluid::lattice_fluid: the lattice Boltzmann fluid solver (seed Section 3.1), lattice units.
//
//   using fluid = mrfluid::lattice_fluid<mrfluid::D2Q9>;                 // BGK, double, two_lattice
//   fluid::params p;
//   p.extent = {64, 32};
//   p.tau = 0.8;
//   p.boundary[1] = {.walls = true, .upper_velocity = {0.01, 0.0}};     // Couette along x
//   fluid f(p);
//   f.initialize_uniform(1.0, {0.0, 0.0});
//   f.run(1000);
//   auto m = f.macroscopic();                                           // rho, u on every node
//
// Template parameters: the lattice (D2Q9, D3Q19: mrfluid::Lattice), the per-node collision policy
// (mrfluid::bgk, mrfluid::trt, mrfluid::psm: mrfluid::CollisionModel), the floating-point type, and
// the streaming scheme (mrfluid::two_lattice or the in-place mrfluid::aa_pattern, lbm/streaming.hpp).
//
// A policy that needs per-node data (psm: the particles covering each node) is stepped with a node
// field, step(field) (mrfluid::NodeField, concepts/collision.hpp; e.g. a solid_coverage): each node
// the policy's collide sees gets field.cell(node) in its context. With the covered-runs hook
// (mrfluid::SplitCollisionModel; psm) each row is split at field.runs(...): the nodes outside them
// go through the policy's plain() collision in the vectorised loop, the runs through its collide;
// other policies, and a plain step(), get the single loop unchanged. A field with run cells
// (mrfluid::RunCellField; solid_coverage: nodes covered by one particle) has its uniform runs
// collided with ctx.cell = field.run_cell(slot), data stored by run, so that they vectorise too,
// and field.finish() called after the sweep.
//
// One step() is one fused stream-collide sweep over all nodes (no allocation, no virtual call),
// then the momentum-exchange wall forces of that step are summed over the wall rows, and every
// params::check_interval steps the density of every node is checked to lie in
// [min_density_ratio, max_density_ratio] * rho0 (this also catches NaN and infinity); otherwise
// mrfluid::instability_error names the step, the node and the value.
//
// Lattice units throughout: h = dt = 1, c_s^2 = 1/3; the viscosity is the collision's,
// collision.viscosity(tau) (BGK and TRT: nu = (tau - 1/2)/3, seed Eq. 3.10).
// Time convention: after n steps the macroscopic fields are the moments of the populations that
// the (n+1)-th collision will see (streamed, bounced back), with the Guo velocity
// u = (sum f c + F/2) / rho. The initial state sets the post-collision populations to equilibrium.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/sizes.hpp"
#include "mrfluid/lattice/invariants.hpp"
#include "mrfluid/lattice/unroll.hpp"
#include "mrfluid/lbm/bgk.hpp"
#include "mrfluid/lbm/boundaries.hpp"
#include "mrfluid/lbm/equilibrium.hpp"
#include "mrfluid/lbm/forcing.hpp"
#include "mrfluid/lbm/macroscopic.hpp"
#include "mrfluid/lbm/node_collision.hpp"
#include "mrfluid/lbm/populations.hpp"
#include "mrfluid/lbm/shifted_window.hpp"
#include "mrfluid/lbm/streaming.hpp"

namespace mrfluid {

/// Parameters of a lattice_fluid, all in lattice units.
template <int D, class Real>
struct fluid_params {
  std::array<std::size_t, D> extent{};               ///< nodes along each axis (>= 1)
  Real tau = Real(1);                                ///< relaxation time (> 1/2; TRT: tau+)
  Real rho0 = Real(1);                               ///< reference density (> 0), used by moving walls
  std::array<Real, D> body_force{};                  ///< body-force density F (force per volume)
  std::array<axis_boundary<D, Real>, D> boundary{};  ///< per axis: periodic or walls; x is periodic
  std::size_t check_interval = 100;                  ///< density/NaN check every N steps (0: never)
  Real min_density_ratio = Real(0.5);                ///< allowed density range, times rho0
  Real max_density_ratio = Real(2);
  aa_blocks blocks = aa_blocks::automatic;  ///< AA streaming through vector blocks (lbm/streaming.hpp)
};

/// Density and velocity at one node (initial conditions, point queries).
template <int D, class Real>
struct node_state {
  Real rho;
  std::array<Real, D> u;
};

template <class L, class Collision = bgk, class Real = double, class Streaming = two_lattice>
class lattice_fluid {
  static_assert(
      Lattice<L>,
      "mrfluid::lattice_fluid: the lattice type does not satisfy mrfluid::Lattice (concepts/lattice.hpp)");
  static_assert(std::floating_point<Real>, "mrfluid::lattice_fluid: Real must be a floating-point type");
  static_assert(
      lattice_invariants::hold<L>(),
      "mrfluid::lattice_fluid: the lattice breaks a moment invariant (weights, isotropy or opposites)");
  static_assert(CollisionModel<Collision, L, Real>,
                "mrfluid::lattice_fluid: the collision type does not satisfy mrfluid::CollisionModel "
                "(concepts/collision.hpp)");
  static_assert(StreamingScheme<Streaming>,
                "mrfluid::lattice_fluid: Streaming must be mrfluid::two_lattice or mrfluid::aa_pattern");

 public:
  using lattice = L;
  using collision_type = Collision;
  using real = Real;
  using streaming = Streaming;
  static constexpr int d = L::d;
  static constexpr int q = L::q;
  static constexpr std::size_t D = static_cast<std::size_t>(L::d);
  static constexpr std::size_t Q = static_cast<std::size_t>(L::q);
  static constexpr bool in_place = std::same_as<Streaming, aa_pattern>;
  /// Whether rows are split into plain and covered runs (the policy has the covered-runs hook).
  static constexpr bool split_rows = SplitCollisionModel<Collision, L, Real>;
  using params = fluid_params<d, Real>;
  using vector = std::array<Real, D>;
  using coordinates = std::array<std::size_t, D>;
  using state = node_state<d, Real>;
  using field = macroscopic_field<d, Real>;

  explicit lattice_fluid(const params& p, Collision collision = Collision{})
      : p_(validated(p)),
        nx_(p.extent[0]),
        ny_(p.extent[1]),
        nz_(D == 3 ? p.extent[D - 1] : 1),
        n_(checked_nodes(p_)),
        omega_(Real(1) / p.tau),
        collision_(std::move(collision)),
        a_(Q, n_) {
    if constexpr (!in_place) b_ = population_storage<Real>(Q, n_);
    delta_ = wall_corrections<L>(p_.boundary, p_.rho0);
    for (std::size_t a = 1; a < D; ++a) has_walls_ = has_walls_ || p_.boundary[a].walls;
    force_on_ = std::any_of(p_.body_force.begin(), p_.body_force.end(), [](Real v) { return v != Real(0); });
    blocks_on_ = p_.blocks == aa_blocks::always ||
                 (p_.blocks == aa_blocks::automatic && detail::shifted_window_by_default &&
                  Q * n_ * sizeof(Real) >= aa_block_threshold_bytes);
    if constexpr (requires { collision_.prepare(omega_); }) collision_.prepare(omega_);
    initialize_uniform(p_.rho0, vector{});
  }

  // ---- set-up -------------------------------------------------------------------------------
  /// Sets every node to equilibrium at fn(coordinates) -> node_state{rho, u}; resets the clock.
  template <class Fn>
  void initialize(Fn&& fn) {
    for (std::size_t z = 0; z < nz_; ++z)
      for (std::size_t y = 0; y < ny_; ++y)
        for (std::size_t x = 0; x < nx_; ++x) {
          const state s = fn(coords(x, y, z));
          require(s.rho > Real(0) && std::isfinite(s.rho), "initial density", s.rho,
                  "must be positive and finite");
          const auto feq = equilibria<L>(s.rho, s.u);
          const std::size_t n = x + nx_ * (y + ny_ * z);
          for (std::size_t i = 0; i < Q; ++i) post_slot(i)[n] = feq[i];
        }
    swapped_ = true;
    t_ = 0;
    wall_force_ = {};
  }
  void initialize_uniform(Real rho, const vector& u) {
    initialize([&](const coordinates&) { return state{rho, u}; });
  }

  // ---- time stepping ------------------------------------------------------------------------
  /// One fused stream-collide step (plus wall-force sums, and the stability check when due).
  void step() {
    no_field none;
    advance(none);
  }
  /// One step with a node field (concepts/collision.hpp): the collision sees field.cell(node) in
  /// ctx.cell, and a policy with the covered-runs hook has the rows split at field.runs(...).
  template <class Field>
  void step(Field& nodes) {
    static_assert(NodeField<Field>,
                  "mrfluid::lattice_fluid::step(field): the field does not satisfy mrfluid::NodeField "
                  "(cell(node), runs(first, count); concepts/collision.hpp)");
    static_assert(CollisionModelFor<Collision, L, Real, Field>,
                  "mrfluid::lattice_fluid::step(field): the collision does not accept this field's cells");
    advance(nodes);
  }
  void run(std::size_t steps) {
    for (std::size_t s = 0; s < steps; ++s) step();
  }
  /// `steps` steps with the same node field (e.g. fixed particles).
  template <class Field>
  void run(std::size_t steps, Field& nodes) {
    for (std::size_t s = 0; s < steps; ++s) step(nodes);
  }

  // ---- queries ------------------------------------------------------------------------------
  /// The parameters checked as the constructor checks them (invalid_parameter naming the first bad
  /// one), for a solver built from the same params elsewhere (mpi/distributed_fluid.hpp).
  [[nodiscard]] static params checked(const params& p) { return validated(p); }
  [[nodiscard]] std::size_t node_count() const noexcept { return n_; }
  [[nodiscard]] const coordinates& extent() const noexcept { return p_.extent; }
  [[nodiscard]] std::size_t steps_done() const noexcept { return t_; }
  [[nodiscard]] const params& parameters() const noexcept { return p_; }
  [[nodiscard]] Real tau() const noexcept { return p_.tau; }
  /// The lattice kinematic viscosity, as the collision reports it for tau.
  [[nodiscard]] Real viscosity() const noexcept { return Real(collision_.viscosity(p_.tau)); }
  [[nodiscard]] Collision& collision() noexcept { return collision_; }
  [[nodiscard]] const Collision& collision() const noexcept { return collision_; }
  /// Bytes of population storage (for the roofline: 2 Q sizeof(Real) are moved per node update).
  [[nodiscard]] std::size_t population_bytes() const noexcept {
    return a_.bytes() + (in_place ? 0 : b_.bytes());
  }

  /// Density and Guo velocity at one node (gathers its Q incoming populations). Checked: a
  /// coordinate outside the lattice throws invalid_parameter naming it ("at: coordinate y").
  [[nodiscard]] state at(const coordinates& x) const {
    static constexpr const char* axis_names[3] = {"at: coordinate x", "at: coordinate y", "at: coordinate z"};
    for (std::size_t a = 0; a < D; ++a) {
      if (x[a] >= p_.extent[a])
        throw_invalid(axis_names[a], x[a], "must be below the extent " + detail::to_text(p_.extent[a]));
    }
    return at_unchecked(x);
  }
  /// at() without the coordinate check, for loops that stay inside the extent.
  [[nodiscard]] state at_unchecked(const coordinates& x) const noexcept {
    std::array<Real, Q> f;
    gather(x, f);
    Real rho;
    vector j;
    moments<L>(f, rho, j);
    return {rho, guo_velocity(j, rho, p_.body_force)};
  }

  /// Density and velocity on every node (allocates the field once; reuse it to avoid that).
  void macroscopic(field& m) const {
    m.extent = p_.extent;
    m.rho.resize(n_);
    for (auto& c : m.u) c.resize(n_);
    for (std::size_t z = 0; z < nz_; ++z)
      for (std::size_t y = 0; y < ny_; ++y)
        for (std::size_t x = 0; x < nx_; ++x) {
          const std::size_t n = x + nx_ * (y + ny_ * z);
          const state s = at_unchecked(coords(x, y, z));
          m.rho[n] = s.rho;
          for (std::size_t a = 0; a < D; ++a) m.u[a][n] = s.u[a];
        }
  }
  [[nodiscard]] field macroscopic() const {
    field m;
    macroscopic(m);
    return m;
  }

  /// Total mass sum_x sum_i f_i (accumulated in double).
  [[nodiscard]] double total_mass() const noexcept {
    double m = 0;
    for (std::size_t i = 0; i < Q; ++i) {
      const Real* a = a_[i];
      double s = 0;
      for (std::size_t n = 0; n < n_; ++n) s += double(a[n]);
      m += s;
    }
    return m;
  }
  /// Total momentum sum_x rho u (Guo velocity, accumulated in double).
  [[nodiscard]] std::array<double, D> total_momentum() const {
    std::array<double, D> j{};
    for (std::size_t z = 0; z < nz_; ++z)
      for (std::size_t y = 0; y < ny_; ++y)
        for (std::size_t x = 0; x < nx_; ++x) {
          const state s = at_unchecked(coords(x, y, z));
          for (std::size_t a = 0; a < D; ++a) j[a] += double(s.rho) * double(s.u[a]);
        }
    return j;
  }

  /// Checkpoint: writes the state (populations, step count, AA parity, last wall forces) as
  /// sections "<prefix>extent", "<prefix>real_bytes", "<prefix>steps", "<prefix>swapped",
  /// "<prefix>populations" (Q x nodes, direction-major, no padding) and "<prefix>wall_force" into a
  /// writer with add(name, std::vector<T>) (io/checkpoint.hpp). The parameters are not written: a
  /// restart rebuilds the fluid from the same params, then load()s; the run continues bit for bit.
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    std::vector<std::uint64_t> ext(D);
    for (std::size_t a = 0; a < D; ++a) ext[a] = p_.extent[a];
    w.add(prefix + "extent", ext);
    w.add_scalar(prefix + "real_bytes", static_cast<std::uint64_t>(sizeof(Real)));
    w.add_scalar(prefix + "steps", static_cast<std::uint64_t>(t_));
    w.add_scalar(prefix + "swapped", static_cast<std::uint8_t>(swapped_ ? 1 : 0));
    std::vector<Real> pop(Q * n_);
    for (std::size_t i = 0; i < Q; ++i) std::copy(a_[i], a_[i] + n_, pop.begin() + std::ptrdiff_t(i * n_));
    w.add(prefix + "populations", pop);
    std::vector<double> wf;
    for (const auto& face : wall_force_) wf.insert(wf.end(), face.begin(), face.end());
    w.add(prefix + "wall_force", wf);
  }
  /// Restores a state written by save() from a reader with scalar<T>(name) and read(name, vector&).
  /// A checkpoint of another extent or floating-point type is refused (invalid_parameter) before
  /// anything is changed.
  /// Every section is read into a buffer of the size this fluid expects (a stored length that
  /// differs is refused by the reader, naming the section and both lengths) and checked before
  /// anything is changed: a refused load leaves the fluid as it was.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    std::vector<std::uint64_t> ext(D);
    r.read(prefix + "extent", std::span<std::uint64_t>(ext));
    for (std::size_t a = 0; a < D; ++a)
      require(ext[a] == p_.extent[a], prefix + "extent", ext[a],
              "the checkpoint was written for another extent");
    const auto bytes = r.template scalar<std::uint64_t>(prefix + "real_bytes");
    require(bytes == sizeof(Real), prefix + "real_bytes", bytes,
            "the checkpoint was written with another floating-point type");
    std::vector<Real> pop(Q * n_);
    r.read(prefix + "populations", std::span<Real>(pop));
    std::vector<double> wf(2 * D * D);
    r.read(prefix + "wall_force", std::span<double>(wf));
    const auto steps = r.template scalar<std::uint64_t>(prefix + "steps");
    const auto swapped = r.template scalar<std::uint8_t>(prefix + "swapped");
    require(swapped <= 1 && (in_place || swapped == 1), prefix + "swapped", int(swapped),
            in_place ? "must be 0 or 1" : "must be 1 with two_lattice streaming");
    for (std::size_t k = 0; k < pop.size(); ++k) {
      if (!std::isfinite(pop[k]))
        throw_invalid(prefix + "populations[" + std::to_string(k) + "]", pop[k], "must be finite");
    }
    for (std::size_t i = 0; i < Q; ++i)
      std::copy(pop.begin() + std::ptrdiff_t(i * n_), pop.begin() + std::ptrdiff_t((i + 1) * n_), a_[i]);
    for (std::size_t f = 0; f < 2 * D; ++f)
      for (std::size_t a = 0; a < D; ++a) wall_force_[f][a] = wf[f * D + a];
    t_ = static_cast<std::size_t>(steps);
    swapped_ = swapped != 0;
  }

  /// Force the fluid exerted on the wall at the low (side 0) or high (side 1) end of `axis`
  /// during the last step, by momentum exchange summed over every link crossing that wall.
  [[nodiscard]] std::array<double, D> wall_force(std::size_t axis, std::size_t side) const {
    require(axis >= 1 && axis < D && p_.boundary[axis].walls, "axis", axis, "this axis has no walls");
    require(side <= 1, "side", side, "0 (lower wall) or 1 (upper wall)");
    return wall_force_[2 * axis + side];
  }

 private:
  enum class stream_kind { pull, aa_stream, aa_local };
  /// The node field of a plain step(): the contexts carry no_cell.
  struct no_field {};

  template <class Field>
  void advance(Field& nodes) {
    if constexpr (in_place) {
      if (swapped_) {
        sweep_rows<stream_kind::aa_stream>(nodes);
      } else {
        local_sweep(nodes);
      }
      swapped_ = !swapped_;
    } else {
      sweep_rows<stream_kind::pull>(nodes);
      std::swap(a_, b_);
    }
    if constexpr (uses_run_cells<Field>()) nodes.finish();
    ++t_;
    if (has_walls_) measure_wall_forces();
    if (p_.check_interval != 0 && t_ % p_.check_interval == 0) check_stability();
  }

  static params validated(const params& p) {
    static constexpr const char* axis_names[3] = {"x", "y", "z"};
    for (std::size_t a = 0; a < D; ++a)
      require(p.extent[a] >= 1, std::string("extent.") + axis_names[a], p.extent[a],
              "the domain needs at least one node along every axis");
    require(p.tau > Real(0.5) && std::isfinite(p.tau), "tau", p.tau,
            "the relaxation time must exceed 1/2 (viscosity nu = (tau - 1/2)/3 > 0)");
    require(p.rho0 > Real(0) && std::isfinite(p.rho0), "rho0", p.rho0,
            "the reference density must be positive");
    require(p.blocks == aa_blocks::automatic || p.blocks == aa_blocks::always || p.blocks == aa_blocks::never,
            "blocks", int(p.blocks), "must be aa_blocks::automatic, always or never");
    for (std::size_t a = 0; a < D; ++a)
      require(std::isfinite(p.body_force[a]), std::string("body_force.") + axis_names[a], p.body_force[a],
              "must be finite");
    require(!p.boundary[0].walls, "boundary.x.walls", p.boundary[0].walls,
            "walls are supported on y (and z) only; the x axis is periodic");
    const double cs = std::sqrt(double(L::template cs2<Real>));
    for (std::size_t a = 1; a < D; ++a) {
      if (!p.boundary[a].walls) continue;
      for (int side = 0; side < 2; ++side) {
        const auto& uw = side == 0 ? p.boundary[a].lower_velocity : p.boundary[a].upper_velocity;
        const std::string name =
            std::string("boundary.") + axis_names[a] + (side == 0 ? ".lower_velocity" : ".upper_velocity");
        require(uw[a] == Real(0), name + "." + axis_names[a], uw[a],
                "a wall moves tangentially only (no velocity normal to it)");
        double s = 0;
        for (std::size_t b = 0; b < D; ++b) s += double(uw[b]) * double(uw[b]);
        const double mach = std::sqrt(s) / cs;
        require(std::isfinite(mach) && mach <= max_wall_mach, name + " (lattice Mach |u_w|/c_s)", mach,
                "must not exceed mrfluid::max_wall_mach = 0.3");
      }
    }
    require(p.min_density_ratio > Real(0) && p.min_density_ratio < Real(1), "min_density_ratio",
            p.min_density_ratio, "must lie in (0, 1)");
    require(p.max_density_ratio > Real(1) && std::isfinite(p.max_density_ratio), "max_density_ratio",
            p.max_density_ratio, "must exceed 1");
    return p;
  }

  /// The node count, refused (invalid_parameter naming the extent and the bytes needed) when the
  /// product of the extents overflows or the populations would not fit the machine's memory.
  static std::size_t checked_nodes(const params& p) {
    const std::size_t n = checked_product(p.extent, "extent");
    // Q populations per node, in one or two lattices, plus the padding of population_storage
    const std::string ext = detail::extent_text(p.extent);
    const std::size_t copies = in_place ? 1 : 2, slack = 64;
    require(n <= std::numeric_limits<std::size_t>::max() - slack, "extent", ext, "too many nodes");
    (void)require_allocation(checked_multiply(n + slack, Q * copies, "extent", ext), sizeof(Real), "extent",
                             ext);
    return n;
  }

  [[nodiscard]] coordinates coords(std::size_t x, std::size_t y, std::size_t z) const noexcept {
    coordinates c{};
    c[0] = x;
    c[1] = y;
    if constexpr (D == 3) c[2] = z;
    return c;
  }

  /// Where the link from row (y, z) along sign * c_i leads: the row it reaches (periodic wrap), or
  /// the wall face it crosses (2 axis + side; -1 if none). The first walled axis crossed wins,
  /// which attributes edge links of a duct to the y wall, consistently everywhere.
  struct link {
    std::size_t row;
    int face;
  };
  [[nodiscard]] link follow(std::size_t y, std::size_t z, std::size_t i, int sign) const noexcept {
    std::array<std::ptrdiff_t, 3> v{0, std::ptrdiff_t(y), std::ptrdiff_t(z)};
    const std::array<std::ptrdiff_t, 3> len{std::ptrdiff_t(nx_), std::ptrdiff_t(ny_), std::ptrdiff_t(nz_)};
    for (std::size_t a = 1; a < D; ++a) {
      v[a] += sign * L::c[i][a];
      if (v[a] < 0 || v[a] >= len[a]) {
        if (p_.boundary[a].walls) return {0, int(2 * a + (v[a] < 0 ? 0 : 1))};
        v[a] = (v[a] + len[a]) % len[a];
      }
    }
    return {std::size_t(v[1]) + ny_ * std::size_t(v[2]), -1};
  }

  /// The array holding the post-collision population f_j* in the post-collision layout
  /// (two_lattice: A_j; aa_pattern after a local step or initialisation: A_opp(j)).
  [[nodiscard]] Real* post_slot(std::size_t j) noexcept {
    if constexpr (in_place) {
      return a_[std::size_t(L::opposite[j])];
    } else {
      return a_[j];
    }
  }
  [[nodiscard]] const Real* post_slot(std::size_t j) const noexcept {
    if constexpr (in_place) {
      return a_[std::size_t(L::opposite[j])];
    } else {
      return a_[j];
    }
  }

  /// The Q incoming populations of node x (what the next collision will see).
  void gather(const coordinates& c, std::array<Real, Q>& f) const noexcept {
    const std::size_t x = c[0], y = c[1], z = D == 3 ? c[D - 1] : 0;
    const std::size_t n = x + nx_ * (y + ny_ * z);
    if (in_place && !swapped_) {
      for (std::size_t i = 0; i < Q; ++i) f[i] = a_[i][n];
      return;
    }
    for (std::size_t i = 0; i < Q; ++i) {
      const link l = follow(y, z, i, -1);
      if (l.face >= 0) {
        f[i] = post_slot(std::size_t(L::opposite[i]))[n] + delta_[std::size_t(l.face)][i];
      } else {
        const std::size_t xs = wrap(std::ptrdiff_t(x) - L::c[i][0]);
        f[i] = post_slot(i)[xs + nx_ * l.row];
      }
    }
  }
  [[nodiscard]] std::size_t wrap(std::ptrdiff_t x) const noexcept {
    const auto nx = std::ptrdiff_t(nx_);
    return std::size_t(x < 0 ? x + nx : (x >= nx ? x - nx : x));
  }

  /// Where a node's context cell comes from: none (plain step, or a plain stretch: coll is the
  /// policy's plain() collision), the field's cell(node), or its run_cell(slot) (a uniform run).
  enum class cell_source { none, field, run };
  template <class Field, cell_source Source>
  static auto cell_type_of() {
    if constexpr (Source == cell_source::none || std::is_same_v<Field, no_field>) {
      return no_cell{};
    } else if constexpr (Source == cell_source::field) {
      return field_cell_t<Field>{};
    } else {
      return std::remove_cvref_t<decltype(std::declval<Field&>().run_cell(std::size_t{}))>{};
    }
  }
  template <class Field, cell_source Source>
  using cell_t = decltype(cell_type_of<Field, Source>());

  /// Whether the uniform runs of the field go through the policy's collide with run cells.
  template <class Field>
  static constexpr bool uses_run_cells() {
    if constexpr (split_rows && RunCellField<Field>) {
      return requires(const Collision& c,
                      const collision_context<L, Real, cell_t<Field, cell_source::run>>& ctx,
                      std::array<Real, Q>& f) {
        c.collide(ctx, f);
      };
    } else {
      return false;
    }
  }

  /// Moments, Guo velocity and the collision policy `coll` at one node; the context's cell comes
  /// from `Source` (slot: the run-cell index, for cell_source::run).
  template <bool Force, cell_source Source, class C, class Field>
  MRFLUID_ALWAYS_INLINE void collide_node(C& coll, std::size_t node, std::size_t slot, std::array<Real, Q>& f,
                                          const vector& force, Real omega, Field& nodes) {
    using cell = cell_t<Field, Source>;
    cell c{};
    if constexpr (std::is_same_v<cell, no_cell>) {
      (void)slot;
    } else if constexpr (Source == cell_source::field) {
      c = nodes.cell(node);
    } else {
      c = nodes.run_cell(slot);
    }
    collide_populations<Force, L>(coll, node, c, f, force, omega);
  }

  /// Per-row addressing: f_i = src_i[x - cx_i] (+ radd_i), dst_i[x + cx_i] = f_i* (+ wadd_i), with
  /// the shifts applied only where the scheme streams. A bounced link points src/dst at the node's
  /// own slot of the opposite direction, pre-shifted by cx_i so the same index expression works.
  struct row_plan {
    std::array<Real*, Q> src;
    std::array<Real*, Q> dst;
    std::array<Real, Q> radd, wadd;
    std::array<bool, Q> rbounce, wbounce;
  };

  // flatten: everything the kernel calls (moments, the collision policy, the unrolled direction
  // lambdas) is inlined into the loop, which then vectorises across x. With the covered-runs hook
  // the interior [x0, x1) is cut at the policy's runs: plain stretches run the same loop with the
  // plain collision (vectorised), covered runs with the policy's collide.
  // The policy (and its plain() collision) is copied into locals for the row: the compiler then
  // knows the population stores cannot change it, and hoists what it computes from its parameters
  // (e.g. TRT's tau-) out of the loop.
  template <bool ReadShift, bool WriteShift, bool Wall, bool Force, class Field>
  [[gnu::flatten]] void run_row(const row_plan& plan, std::size_t offset, std::size_t length, Field& nodes) {
    // In place (AA), direction i is written where direction opp(i) is read: dst_i == src_opp(i).
    // Using that identity halves the pointers the loop keeps live (9 instead of 18 for D2Q9).
    const std::array<Real*, Q> src = plan.src;
    const std::array<Real*, Q> dst = in_place ? std::array<Real*, Q>{} : plan.dst;
    auto out = [&](auto i) -> Real* {
      if constexpr (in_place) {
        return src[std::size_t(L::opposite[i])];
      } else {
        return dst[i];
      }
    };
    const std::array<Real, Q> radd = plan.radd, wadd = plan.wadd;
    const vector force = p_.body_force;
    const Real omega = omega_;
    const auto len = std::ptrdiff_t(length);
    constexpr bool shifts = ReadShift || WriteShift;
    const std::ptrdiff_t x0 = shifts ? 1 : 0, x1 = shifts ? len - 1 : len;
    constexpr bool split = split_rows && !std::is_same_v<Field, no_field>;
    Collision coll = collision_;
    auto plain_coll = [&] {
      if constexpr (split) {
        return collision_.plain();
      } else {
        return no_cell{};
      }
    }();
    // slot0 + x: the run-cell index of node x (cell_source::run only).
    const auto span = [&](auto source, std::ptrdiff_t begin, std::ptrdiff_t end, std::ptrdiff_t slot0) {
      constexpr cell_source src_kind = decltype(source)::value;
      const auto node_loop = [&](std::ptrdiff_t lo, std::ptrdiff_t hi) {
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep
#endif
        for (std::ptrdiff_t x = lo; x < hi; ++x) {
          std::array<Real, Q> f;
          unroll<Q>([&](auto i) {
            constexpr int cx = ReadShift ? L::c[i][0] : 0;
            f[i] = src[i][x - cx];
            if constexpr (Wall) f[i] += radd[i];
          });
          if constexpr (src_kind == cell_source::none) {
            collide_node<Force, src_kind>(plain_coll, offset + std::size_t(x), 0, f, force, omega, nodes);
          } else {
            collide_node<Force, src_kind>(coll, offset + std::size_t(x), std::size_t(slot0 + x), f, force,
                                          omega, nodes);
          }
          unroll<Q>([&](auto i) {
            constexpr int cx = WriteShift ? L::c[i][0] : 0;
            if constexpr (Wall && WriteShift) {
              out(i)[x + cx] = f[i] + wadd[i];
            } else {
              out(i)[x + cx] = f[i];
            }
          });
        }
      };
      std::ptrdiff_t x = begin;
#if MRFLUID_SHIFTED_WINDOW
      // D2Q9 with BGK only: with more arrays (D3Q19) or more arithmetic (TRT) the blocks' extra
      // registers cost more than the aligned loads gain (docs/performance.md)
      if constexpr (in_place && ReadShift && WriteShift && !Wall && Q <= 9) {
        constexpr bool plain_stretch =
            src_kind == cell_source::none && std::is_same_v<decltype(plain_coll), bgk>;
        constexpr bool plain_row = std::is_same_v<Field, no_field> && std::is_same_v<Collision, bgk>;
        if constexpr (plain_stretch || plain_row) {
          const auto [first, last] = blocks_on_ ? block_range(begin, end, offset, length)
                                                : std::pair<std::ptrdiff_t, std::ptrdiff_t>{begin, begin};
          if (first < last) {
            node_loop(begin, first);  // before the blocks: the first block reads one node before it
            if constexpr (plain_stretch) {
              stream_blocks<Force>(src, plain_coll, first, last, offset, force, omega, nodes);
            } else {
              stream_blocks<Force>(src, coll, first, last, offset, force, omega, nodes);
            }
            x = last;
          }
        }
      }
#endif
      node_loop(x, end);
    };
    using none_t = std::integral_constant<cell_source, cell_source::none>;
    using field_t = std::integral_constant<cell_source, cell_source::field>;
    if constexpr (split) {
      const std::span<const node_run> runs = nodes.runs(offset, length);
      const auto off = std::ptrdiff_t(offset);
      std::ptrdiff_t x = x0;
      for (const node_run& r : runs) {
        const std::ptrdiff_t lo = std::max(std::ptrdiff_t(r.lo) - off, x);
        const std::ptrdiff_t hi = std::min(std::ptrdiff_t(r.hi) - off, x1);
        if (lo >= hi) continue;
        span(none_t{}, x, lo, 0);
        if constexpr (uses_run_cells<Field>()) {
          if (r.uniform) {
            const std::ptrdiff_t slot0 = std::ptrdiff_t(r.slot) - (std::ptrdiff_t(r.lo) - off);
            span(std::integral_constant<cell_source, cell_source::run>{}, lo, hi, slot0);
          } else {
            span(field_t{}, lo, hi, 0);
          }
        } else {
          span(field_t{}, lo, hi, 0);
        }
        x = hi;
      }
      span(none_t{}, x, x1, 0);
    } else {
      span(field_t{}, x0, x1, 0);
    }
    if constexpr (shifts) {
      // The two end nodes of the row wrap around the periodic x axis.
      for (std::ptrdiff_t x : {std::ptrdiff_t(0), len - 1}) {
        if (x == len - 1 && len == 1) break;
        std::array<Real, Q> f;
        unroll<Q>([&](auto i) {
          constexpr int cx = L::c[i][0];
          const std::ptrdiff_t xs =
              (!ReadShift || plan.rbounce[i]) ? x - (ReadShift ? cx : 0) : std::ptrdiff_t(wrap(x - cx));
          f[i] = src[i][xs];
          if constexpr (Wall) f[i] += radd[i];
        });
        collide_node<Force, cell_source::field>(coll, offset + std::size_t(x), 0, f, force, omega, nodes);
        unroll<Q>([&](auto i) {
          constexpr int cx = L::c[i][0];
          const std::ptrdiff_t xd =
              (!WriteShift || plan.wbounce[i]) ? x + (WriteShift ? cx : 0) : std::ptrdiff_t(wrap(x + cx));
          if constexpr (Wall && WriteShift) {
            out(i)[xd] = f[i] + wadd[i];
          } else {
            out(i)[xd] = f[i];
          }
        });
      }
    }
  }

#if MRFLUID_SHIFTED_WINDOW
  /// The vector blocks [first, last) of the nodes [begin, end) of a row of `length` nodes at
  /// `offset`: from the first node whose row offset is a multiple of the block (every block aligned
  /// when the row length is), whole blocks whose reads stay in the row (one block beyond the last
  /// for a window read at x + 1). first == last: no block fits.
  [[nodiscard]] static std::pair<std::ptrdiff_t, std::ptrdiff_t> block_range(std::ptrdiff_t begin,
                                                                             std::ptrdiff_t end,
                                                                             std::size_t offset,
                                                                             std::size_t length) noexcept {
    constexpr auto W = std::ptrdiff_t(detail::block_lanes<Real>);
    const std::ptrdiff_t first =
        begin + (W - std::ptrdiff_t((offset + std::size_t(begin)) % std::size_t(W))) % W;
    const std::ptrdiff_t blocks = std::min((end - first) / W, (std::ptrdiff_t(length) - first) / W - 1);
    return blocks > 0 ? std::pair{first, first + blocks * W} : std::pair{begin, begin};
  }

  /// The AA streaming step over the blocks [first, last) (block_range) of an interior row's plain
  /// nodes, their shifted reads from aligned loads (lbm/shifted_window.hpp): the same per-node
  /// arithmetic as the plain loop, lane by lane. The nodes before `first` must be done already.
  template <bool Force, class Coll, class Field>
  [[gnu::flatten]] void stream_blocks(const std::array<Real*, Q>& src, Coll& coll, std::ptrdiff_t first,
                                      std::ptrdiff_t last, std::size_t offset, const vector& force,
                                      Real omega, Field& nodes) {
    constexpr auto W = std::ptrdiff_t(detail::block_lanes<Real>);
    std::array<detail::shifted_window<-1, Real>, Q> left;
    std::array<detail::shifted_window<1, Real>, Q> right;
    alignas(detail::block_bytes) std::array<std::array<Real, std::size_t(W)>, Q> lanes;
    const auto block = [&](std::ptrdiff_t x, auto is_first) {
      unroll<Q>([&](auto i) {
        constexpr int shift = -L::c[i][0];  // direction i is read at x - c_i
        detail::block_vector<Real> v;
        if constexpr (shift == 0) {
          v = detail::load_block(src[i] + x);
        } else if constexpr (shift < 0) {
          v = is_first ? left[i].first(src[i], x) : left[i].next(src[i], x);
        } else {
          v = is_first ? right[i].first(src[i], x) : right[i].next(src[i], x);
        }
        std::memcpy(lanes[i].data(), &v, sizeof v);
      });
#pragma GCC unroll 1
      for (std::size_t l = 0; l < std::size_t(W); ++l) {
        std::array<Real, Q> f;
        unroll<Q>([&](auto i) { f[i] = lanes[i][l]; });
        collide_node<Force, cell_source::none>(coll, offset + std::size_t(x) + l, 0, f, force, omega, nodes);
        unroll<Q>([&](auto i) { lanes[i][l] = f[i]; });
      }
      // in place: direction i goes where direction opp(i) was read (its window, read above)
      unroll<Q>([&](auto i) {
        constexpr int cx = L::c[i][0];
        std::memcpy(src[std::size_t(L::opposite[i])] + x + cx, lanes[i].data(), sizeof(lanes[i]));
      });
    };
    block(first, std::true_type{});
    for (std::ptrdiff_t x = first + W; x < last; x += W) block(x, std::false_type{});
  }
#endif

  template <bool ReadShift, bool WriteShift, class Field>
  void dispatch_row(const row_plan& plan, bool wall, std::size_t offset, std::size_t length, Field& nodes) {
    if (wall) {
      if (force_on_) {
        run_row<ReadShift, WriteShift, true, true>(plan, offset, length, nodes);
      } else {
        run_row<ReadShift, WriteShift, true, false>(plan, offset, length, nodes);
      }
    } else {
      if (force_on_) {
        run_row<ReadShift, WriteShift, false, true>(plan, offset, length, nodes);
      } else {
        run_row<ReadShift, WriteShift, false, false>(plan, offset, length, nodes);
      }
    }
  }

  /// The streaming sweeps (two_lattice pull, AA streaming step), row by row, the rows split over
  /// the threads (core/parallel.hpp): every node is written by its own row only, so the result does
  /// not depend on the thread count.
  template <stream_kind Kind, class Field>
  void sweep_rows(Field& nodes) {
    const std::span<const std::size_t> split = row_split(nodes);
    parallel_chunks(split.size() - 1, split.size() - 1, [&](std::size_t c, std::size_t, std::size_t) {
      row_plan plan{};
      for (std::size_t row = split[c]; row < split[c + 1]; ++row)
        sweep_row<Kind>(plan, row % ny_, row / ny_, nodes);
    });
  }

  /// The rows of each thread's chunk, as boundaries (chunks + 1 of them): equal rows, or, with a
  /// field that works in bands of rows (solid_coverage::rows_per_band), the rows of the band chunks
  /// its own threads take, so that each thread reads the cells it built. Any split gives the same
  /// bits.
  template <class Field>
  std::span<const std::size_t> row_split(Field& nodes) {
    constexpr bool banded = requires { nodes.rows_per_band(); };
    const std::size_t rows = ny_ * nz_;
    std::size_t unit = rows_per_chunk();
    if constexpr (banded) unit = std::max<std::size_t>(1, nodes.rows_per_band());
    const std::size_t units = (rows + unit - 1) / unit;
    const std::size_t chunks = banded ? chunk_count(units) : chunk_count(rows, unit);
    if (split_.size() < chunks + 1) split_.resize(chunks + 1);
    for (std::size_t c = 0; c <= chunks; ++c)
      split_[c] =
          banded ? std::min(rows, chunk_begin(units, c, chunks) * unit) : chunk_begin(rows, c, chunks);
    return {split_.data(), chunks + 1};
  }

  template <stream_kind Kind, class Field>
  void sweep_row(row_plan& plan, std::size_t y, std::size_t z, Field& nodes) {
    const std::size_t row = y + ny_ * z, off = row * nx_;
    bool wall = false;
    for (std::size_t i = 0; i < Q; ++i) {
      const auto o = std::size_t(L::opposite[i]);
      const int cx = L::c[i][0];
      const link in = follow(y, z, i, -1);
      plan.rbounce[i] = in.face >= 0;
      plan.radd[i] = in.face >= 0 ? delta_[std::size_t(in.face)][i] : Real(0);
      plan.wadd[i] = Real(0);
      plan.wbounce[i] = false;
      wall = wall || in.face >= 0;
      if constexpr (Kind == stream_kind::pull) {
        plan.src[i] = in.face >= 0 ? a_[o] + off + cx : a_[i] + in.row * nx_;
        plan.dst[i] = b_[i] + off;
      } else {
        plan.src[i] = in.face >= 0 ? a_[i] + off + cx : a_[o] + in.row * nx_;
        const link out = follow(y, z, i, +1);
        plan.wbounce[i] = out.face >= 0;
        plan.wadd[i] = out.face >= 0 ? delta_[std::size_t(out.face)][o] : Real(0);
        plan.dst[i] = out.face >= 0 ? a_[o] + off - cx : a_[i] + out.row * nx_;
        wall = wall || out.face >= 0;
      }
    }
    if constexpr (in_place) {
      for (std::size_t i = 0; i < Q; ++i) assert(plan.dst[i] == plan.src[std::size_t(L::opposite[i])]);
    }
    if constexpr (Kind == stream_kind::pull) {
      dispatch_row<true, false>(plan, wall, off, nx_, nodes);
    } else {
      dispatch_row<true, true>(plan, wall, off, nx_, nodes);
    }
  }

  /// AA local step: no streaming, so a chunk of whole rows is one contiguous loop.
  template <class Field>
  void local_sweep(Field& nodes) {
    const std::span<const std::size_t> split = row_split(nodes);
    parallel_chunks(split.size() - 1, split.size() - 1, [&](std::size_t c, std::size_t, std::size_t) {
      row_plan plan{};
      const std::size_t off = split[c] * nx_;
      for (std::size_t i = 0; i < Q; ++i) {
        plan.src[i] = a_[i] + off;
        plan.dst[i] = a_[std::size_t(L::opposite[i])] + off;
      }
      dispatch_row<false, false>(plan, false, off, (split[c + 1] - split[c]) * nx_, nodes);
    });
  }

  /// Rows below which a thread is not worth its start (~4096 nodes: a few microseconds of work).
  [[nodiscard]] std::size_t rows_per_chunk() const noexcept { return std::max<std::size_t>(1, 4096 / nx_); }

  /// Momentum exchange over every wall link of the last step (see lbm/boundaries.hpp). A face's
  /// rows run on threads (3D), every outgoing direction's sum in fixed blocks of rows: the same bits
  /// for any thread count (2D: one row, the plain sum).
  void measure_wall_forces() {
    wall_force_ = {};
    // After a local step or a pull step, f_k* sits in the post-collision slot; after an AA
    // streaming step the bounced value f_k* + delta_o sits in the natural slot A_o.
    const bool natural = in_place && !swapped_;
    struct link_sums {  // per direction k: the sum of f over the face's links, and their count
      std::array<double, Q> sum{};
      std::array<std::size_t, Q> links{};
      link_sums& operator+=(const link_sums& o) {
        for (std::size_t k = 0; k < Q; ++k) sum[k] += o.sum[k], links[k] += o.links[k];
        return *this;
      }
    };
    for (std::size_t a = 1; a < D; ++a) {
      if (!p_.boundary[a].walls) continue;
      for (std::size_t side = 0; side < 2; ++side) {
        const std::size_t face = 2 * a + side;
        const std::size_t fixed = side == 0 ? 0 : (a == 1 ? ny_ : nz_) - 1;
        const std::size_t other = a == 1 ? nz_ : ny_;
        const auto outgoing = [&](std::size_t k) { return L::c[k][a] == (side == 0 ? -1 : 1); };
        const link_sums total = ordered_sum<link_sums>(
            other,
            [&](std::size_t first, std::size_t last) {
              link_sums part;
              for (std::size_t k = 0; k < Q; ++k) {
                if (!outgoing(k)) continue;
                const Real* slot = natural ? a_[std::size_t(L::opposite[k])] : post_slot(k);
                for (std::size_t s = first; s < last; ++s) {
                  const std::size_t y = a == 1 ? fixed : s, z = a == 1 ? s : fixed;
                  if (follow(y, z, k, +1).face != int(face)) continue;  // edge link owned by another wall
                  const Real* row = slot + (y + ny_ * z) * nx_;
                  for (std::size_t x = 0; x < nx_; ++x) part.sum[k] += double(row[x]);
                  part.links[k] += nx_;
                }
              }
              return part;
            },
            rows_per_chunk());
        std::array<double, D>& force = wall_force_[face];
        for (std::size_t k = 0; k < Q; ++k) {
          if (!outgoing(k)) continue;
          const double dlt = double(delta_[face][std::size_t(L::opposite[k])]);
          const double links = double(total.links[k]);
          const double fk2 = natural ? 2.0 * total.sum[k] - 2.0 * dlt * links : 2.0 * total.sum[k];
          const double momentum = fk2 + dlt * links;
          for (std::size_t b = 0; b < D; ++b) force[b] += double(L::c[k][b]) * momentum;
        }
      }
    }
  }

  /// Density of every node in range (NaN fails the comparison too); throws instability_error.
  void check_stability() const {
    // rows on threads; the lowest bad row's error is the one rethrown, as a serial check would
    parallel_for(
        ny_ * nz_, [&](std::size_t first, std::size_t last) { check_rows(first, last); }, rows_per_chunk());
  }

  void check_rows(std::size_t first, std::size_t last) const {
    const Real lo = p_.min_density_ratio * p_.rho0, hi = p_.max_density_ratio * p_.rho0;
    for (std::size_t r = first; r < last; ++r) {
      const std::size_t off = r * nx_;
      int bad = 0;
      for (std::size_t x = 0; x < nx_; ++x) {
        Real rho(0);
        unroll<Q>([&](auto i) { rho += a_[i][off + x]; });
        bad |= int(!(rho >= lo && rho <= hi));
      }
      if (bad == 0) continue;
      for (std::size_t x = 0; x < nx_; ++x) {
        Real rho(0);
        for (std::size_t i = 0; i < Q; ++i) rho += a_[i][off + x];
        if (rho >= lo && rho <= hi) continue;
        std::ostringstream os;
        os.precision(10);
        const std::size_t y = r % ny_, z = r / ny_;
        os << "mrfluid: lattice_fluid: density rho = " << rho << " at node (" << x << ", " << y;
        if constexpr (D == 3) os << ", " << z;
        os << ") [index " << off + x << "] left the allowed range [" << lo << ", " << hi
           << "] (min/max_density_ratio * rho0) at step " << t_
           << ": the run is unstable (tau too close to 1/2, or velocity or force too large)";
        throw instability_error(os.str(), t_);
      }
    }
  }

  params p_;
  std::size_t nx_, ny_, nz_, n_;
  Real omega_;
  [[no_unique_address]] Collision collision_;
  population_storage<Real> a_, b_;
  std::array<std::array<Real, Q>, 2 * D> delta_{};
  std::array<std::array<double, D>, 2 * D> wall_force_{};
  std::vector<std::size_t> split_;  ///< the threads' row chunks (row_split)
  bool has_walls_ = false, force_on_ = false, swapped_ = true;
  bool blocks_on_ = false;  ///< the AA streaming step through vector blocks (params::blocks)
  std::size_t t_ = 0;
};

}  // namespace mrfluid
