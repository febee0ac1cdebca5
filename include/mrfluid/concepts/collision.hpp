// The CollisionModel concept: the per-node collision policy of the fused stream-collide loop.
//
// Contract. Inside every time step the solver visits each fluid node exactly once. It gathers the
// node's Q incoming (post-streaming, pre-collision) populations into a small local array f, computes
// the density and the Guo-shifted velocity from them, and calls
//
//     policy.collide(ctx, f);
//
// where ctx is a collision_context (below): the linear node index, rho, u, the body-force density
// and the BGK relaxation rate omega = 1/tau of the fluid. On return f must hold the post-collision
// populations, which the solver streams. A policy:
//   - is a small value type held by the solver ([[no_unique_address]]: a stateless policy such as
//     mrfluid::bgk costs no storage and, being inlined, no time);
//   - may hold pointers to side arrays indexed by ctx.node (for the partially saturated cell
//     method: solid fraction and solid velocity in; per-node momentum exchange out). Writes to such
//     arrays must be indexed by ctx.node only: nodes are visited in an unspecified order, possibly
//     several at a time in SIMD lanes, so a policy must carry no other state from node to node;
//   - must not allocate, throw or call anything virtual (it runs once per node per step);
//   - adds the body force itself (it knows its own relaxation), e.g. through lbm/forcing.hpp.
// Optional: a policy may also provide collide(ctx, f, std::false_type{}); the solver calls it
// instead when the body force is zero (ctx.force == 0), so the force terms can be dropped at
// compile time (mrfluid::bgk does). Without it, collide(ctx, f) is called with a zero force.
// ctx.u is the velocity of the Guo scheme, u = (sum_i f_i c_i + F/2) / rho, the physical fluid
// velocity at the node; ctx.node = x + nx (y + ny z).
//
// Optional: covered runs (mrfluid::SplitCollisionModel, below). A policy that behaves like a
// simpler, branch-free collision at most nodes (mrfluid::psm is plain BGK wherever no particle
// covers the node) may declare
//
//     using plain_collision = bgk;                                   // a default-constructible
//                                                                    // CollisionModel
//     std::span<const node_run> covered_runs(std::size_t first, std::size_t count) const noexcept;
//
// covered_runs returns runs [lo, hi) of linear node indices, sorted by lo and disjoint, that
// contain every node of [first, first + count) where collide(ctx, f) may differ from
// plain_collision{}.collide(ctx, f) (runs may reach outside that window; the solver clips them).
// The solver then splits each row: the nodes outside the runs go through plain_collision (inlined
// into the vectorised row loop), the nodes inside through collide. It may still call collide at
// any node (e.g. at the ends of a row), so collide must stay correct everywhere; and at an
// uncovered node the two must agree bit for bit (so that the result does not depend on how a
// row is split, nor on the streaming scheme). The solver calls covered_runs once per row and
// sweep (once for the whole lattice in an AA local sweep), before it touches the row's nodes, and
// keeps the span only for that row: it must be cheap and must not allocate. Without the hook
// (mrfluid::bgk) the row loop is the plain one, unchanged.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <span>

#include "mrfluid/concepts/lattice.hpp"

namespace mrfluid {

template <Lattice L, std::floating_point Real>
struct collision_context {
  std::size_t node;                                        ///< x + nx (y + ny z)
  Real rho;                                                ///< density, sum_i f_i
  std::array<Real, static_cast<std::size_t>(L::d)> u;      ///< velocity (sum f c + F/2) / rho
  std::array<Real, static_cast<std::size_t>(L::d)> force;  ///< body-force density F (lattice units)
  Real omega;                                              ///< 1/tau of the fluid
};

template <Lattice L, std::floating_point Real>
using population_array = std::array<Real, static_cast<std::size_t>(L::q)>;

template <class C, class L, class Real>
concept CollisionModel = Lattice<L> && std::floating_point<Real> && std::copy_constructible<C> &&
    requires(C& c, const collision_context<L, Real>& ctx, population_array<L, Real>& f) {
  { c.collide(ctx, f) } -> std::same_as<void>;
};

/// A run [lo, hi) of linear node indices (x + nx (y + ny z)), lo < hi, within one x-row.
struct node_run {
  std::size_t lo;
  std::size_t hi;
};

/// A CollisionModel with the optional covered-runs hook (see the contract above).
template <class C, class L, class Real>
concept SplitCollisionModel = CollisionModel<C, L, Real> &&
    std::default_initializable<typename C::plain_collision> &&
    CollisionModel<typename C::plain_collision, L, Real> &&
    requires(const C& c, std::size_t first, std::size_t count) {
  { c.covered_runs(first, count) } -> std::convertible_to<std::span<const node_run>>;
};

}  // namespace mrfluid
