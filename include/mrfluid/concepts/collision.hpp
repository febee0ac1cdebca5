// The CollisionModel concept: the per-node collision policy of the fused stream-collide loop,
// and the NodeField concept: per-node data (e.g. the particles covering a node) that reaches the
// policy through the collision context.
//
// Contract. Inside every time step the solver visits each fluid node exactly once. It gathers the
// node's Q incoming (post-streaming, pre-collision) populations into a small local array f, computes
// the density and the Guo-shifted velocity from them, and calls
//
//     policy.collide(ctx, f);
//
// where ctx is a collision_context (below): the linear node index, rho, u, the body-force density,
// the relaxation rate omega = 1/tau of the fluid (tau = fluid_params::tau; a two-relaxation-time
// policy reads it as 1/tau+) and the node's cell data (ctx.cell: no_cell in a plain step(), else
// field.cell(node) of the field passed to lattice_fluid::step(field)). On return f must hold the
// post-collision populations, which the solver streams. A policy:
//   - is a small value type held by the solver ([[no_unique_address]]: a stateless policy such as
//     mrfluid::bgk costs no storage and, being inlined, no time);
//   - holds no pointers into per-node data: what differs from node to node comes in ctx.cell. Writes
//     through the cell (mrfluid::psm writes the force on each covering particle) must concern that
//     node only: nodes are visited in an unspecified order, possibly several at a time in SIMD
//     lanes, so a policy must carry no state from node to node;
//   - must not allocate, throw or call anything virtual (it runs once per node per step);
//   - adds the body force itself (it knows its own relaxation), e.g. through lbm/forcing.hpp;
//   - reports the kinematic viscosity (lattice units) its relaxation time gives,
//     policy.viscosity(tau) (mrfluid::bgk and mrfluid::trt: (tau - 1/2)/3); lattice_fluid::viscosity()
//     asks it.
// A policy's collide should accept a context with any Cell (a template parameter) when it ignores
// the cell, so that it works in a plain step() and inside another policy (psm<bgk>).
// Optional: a policy may also provide collide(ctx, f, std::false_type{}); the solver calls it
// instead when the body force is zero (ctx.force == 0), so the force terms can be dropped at
// compile time (mrfluid::bgk does). Without it, collide(ctx, f) is called with a zero force.
// ctx.u is the velocity of the Guo scheme, u = (sum_i f_i c_i + F/2) / rho, the physical fluid
// velocity at the node; ctx.node = x + nx (y + ny z).
//
// Node fields (mrfluid::NodeField, below). lattice_fluid::step(field) takes any object with
//
//     cell(std::size_t node)                 -> the node's cell data, a small value type (Cell)
//     runs(std::size_t first, std::size_t count) -> std::span<const node_run>
//
// e.g. coupling/solid_fraction.hpp's solid_coverage (Cell = solid_coverage::cell_view, the node's
// covering particles). runs returns runs [lo, hi) of linear node indices, sorted by lo and
// disjoint, that contain every node of [first, first + count) whose cell data may matter (the
// covered nodes; runs may reach outside that window: the solver clips them). It is called once per
// row and sweep (once for the whole lattice in an AA local sweep), before the row's nodes are
// touched, and the span is kept only for that row: it must be cheap and must not allocate. cell()
// is called once per node that goes through the policy's collide (not for the plain stretches
// below), in the same sweep.
//
// Optional: covered runs (mrfluid::SplitCollisionModel, below). A policy that behaves like a
// simpler, branch-free collision at every node outside the field's runs (mrfluid::psm is its fluid
// collision wherever no particle covers the node) may declare
//
//     using plain_collision = bgk;                      // a CollisionModel
//     const plain_collision& plain() const noexcept;    // the one to use (e.g. TRT with its Lambda)
//
// When it is stepped with a field, the solver then splits each row: the nodes outside the field's
// runs go through plain() (inlined into the vectorised row loop), the nodes inside through collide
// with the node's cell. It may still call collide at any node (e.g. at the ends of a row), so
// collide must stay correct everywhere; and at a node outside the runs the two must agree bit for
// bit (so that the result does not depend on how a row is split, nor on the streaming scheme).
// Without the hook (mrfluid::bgk), or in a plain step(), the row loop is the plain one, unchanged.
//
// Optional: run cells, for a field whose runs come in two kinds. A run marked `uniform` (node_run::
// uniform) holds only nodes whose data the field also keeps by run, in arrays indexed by
// node_run::slot + (node - lo) (solid_coverage: the nodes covered by exactly one particle), so that
// a loop over the run reads them contiguously and vectorises. A field that marks runs uniform has
//
//     run_cell(std::size_t slot)   -> the cell of that node, a second cell type (RunCell)
//     finish()                     -> called once after every sweep that used run cells (e.g.
//                                     to copy what the policy wrote there back)
//
// and the solver, when its policy accepts that cell type, collides the nodes of a uniform run with
// ctx.cell = run_cell(slot) instead of cell(node); the two must give the same result bit for bit.
// A uniform run never holds the first or last node of an x-row (the solver may collide those one
// by one through cell(node)).
//
// Optional: prepare(omega). lattice_fluid calls policy.prepare(1/tau) once, in its constructor, so
// that a policy can keep what depends only on the fluid's relaxation rate; collide must still give
// the same result for any ctx.omega without it. (mrfluid::trt keeps nothing: a test of a cached
// value per node would keep the vectorised loops scalar.)
//
// Optional: the weighted hook, for a policy used as the fluid part of mrfluid::psm (bgk, trt):
//
//     template <Lattice L, class Real, class Cell, bool Forced>
//     void weighted_collision(const collision_context<L, Real, Cell>& ctx,
//                             const population_array<L, Real>& f, const population_array<L, Real>& feq,
//                             Real weight, population_array<L, Real>& relax,
//                             population_array<L, Real>& source, std::bool_constant<Forced>) const noexcept;
//
// writes relax_i = weight x (the policy's relaxation of f_i towards feq = f^eq(ctx.rho, ctx.u)) and,
// if Forced, source_i = weight x (its forcing term), so that collide(ctx, f) is f_i += relax_i +
// source_i at weight 1 (up to rounding). psm adds the solid term in between, f_i += relax_i + solid_i
// + source_i, without recomputing the equilibria; a fluid policy without the hook still works
// inside psm (psm then collides a copy and weights the difference).
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <span>
#include <type_traits>
#include <utility>

#include "mrfluid/concepts/lattice.hpp"

namespace mrfluid {

/// The cell data of a node in a plain step() (no node field): nothing.
struct no_cell {};

template <Lattice L, std::floating_point Real, class Cell = no_cell>
struct collision_context {
  std::size_t node;                                        ///< x + nx (y + ny z)
  Real rho;                                                ///< density, sum_i f_i
  std::array<Real, static_cast<std::size_t>(L::d)> u;      ///< velocity (sum f c + F/2) / rho
  std::array<Real, static_cast<std::size_t>(L::d)> force;  ///< body-force density F (lattice units)
  Real omega;                                              ///< 1/tau of the fluid (TRT: 1/tau+)
  [[no_unique_address]] Cell cell{};                       ///< the node's data from the node field
};

template <Lattice L, std::floating_point Real>
using population_array = std::array<Real, static_cast<std::size_t>(L::q)>;

template <class C, class L, class Real>
concept CollisionModel = Lattice<L> && std::floating_point<Real> && std::copy_constructible<C> &&
    requires(C& c, const collision_context<L, Real>& ctx, population_array<L, Real>& f, Real tau) {
  { c.collide(ctx, f) } -> std::same_as<void>;
  { c.viscosity(tau) } -> std::convertible_to<Real>;
};

/// A run [lo, hi) of linear node indices (x + nx (y + ny z)), lo < hi, within one x-row.
struct node_run {
  std::size_t lo;
  std::size_t hi;
  std::size_t slot = 0;  ///< a uniform run: the run-cell index of node lo (see run cells above)
  bool uniform = false;  ///< whether the run's nodes have run cells
};

/// Per-node data for lattice_fluid::step(field) (see the contract above).
template <class F>
concept NodeField = requires(F& field, std::size_t node, std::size_t first, std::size_t count) {
  field.cell(node);
  { field.runs(first, count) } -> std::convertible_to<std::span<const node_run>>;
};

/// A node field with run cells (see the contract above).
template <class F>
concept RunCellField = NodeField<F> && requires(F& field, std::size_t slot) {
  field.run_cell(slot);
  field.finish();
};

/// The cell data type of a node field.
template <NodeField F>
using field_cell_t = std::remove_cvref_t<decltype(std::declval<F&>().cell(std::size_t{}))>;

/// A collision policy that accepts the cells of the node field F.
template <class C, class L, class Real, class F>
concept CollisionModelFor = CollisionModel<C, L, Real> && NodeField<F> &&
    requires(C& c, const collision_context<L, Real, field_cell_t<F>>& ctx, population_array<L, Real>& f) {
  { c.collide(ctx, f) } -> std::same_as<void>;
};

/// A CollisionModel with the optional covered-runs hook (see the contract above).
template <class C, class L, class Real>
concept SplitCollisionModel = CollisionModel<C, L, Real> &&
    CollisionModel<typename C::plain_collision, L, Real> && requires(const C& c) {
  { c.plain() } -> std::convertible_to<const typename C::plain_collision&>;
};

}  // namespace mrfluid
