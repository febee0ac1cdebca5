// One node's collision from its incoming populations f: the moments, the Guo velocity
// u = (sum f c + F/2) / rho (u = sum f c / rho without a force) and the collision policy, through
// its unforced entry point collide(ctx, f, std::false_type) when there is no force and it has one.
// lattice_fluid's kernel and distributed_fluid's both call this, so the two give the same bits.
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/lattice/unroll.hpp"
#include "mrfluid/lbm/macroscopic.hpp"

namespace mrfluid {

/// Collides f in place at node `node` (its index in ctx.node) with context cell `cell`.
template <bool Force, Lattice L, class Real, class Cell, class C>
MRFLUID_ALWAYS_INLINE void collide_populations(C& coll, std::size_t node, const Cell& cell,
                                               std::array<Real, static_cast<std::size_t>(L::q)>& f,
                                               const std::array<Real, static_cast<std::size_t>(L::d)>& force,
                                               Real omega) {
  constexpr auto D = static_cast<std::size_t>(L::d);
  Real rho;
  std::array<Real, D> j;
  moments<L>(f, rho, j);
  collision_context<L, Real, Cell> ctx{node, rho, {}, {}, omega, cell};
  const Real inv = Real(1) / rho;
  if constexpr (Force) {
    ctx.force = force;
    unroll<D>([&](auto a) { ctx.u[a] = (j[a] + Real(0.5) * force[a]) * inv; });
  } else {
    unroll<D>([&](auto a) { ctx.u[a] = j[a] * inv; });
  }
  if constexpr (!Force && requires { coll.collide(ctx, f, std::false_type{}); }) {
    coll.collide(ctx, f, std::false_type{});  // optional unforced entry point
  } else {
    coll.collide(ctx, f);
  }
}

}  // namespace mrfluid
