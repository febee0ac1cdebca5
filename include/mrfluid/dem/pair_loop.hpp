// The one neighbour-loop driver: walks a pair list, computes each pair's minimum-image
// displacement and distance, and hands them to a small inlinable pair evaluator (contact,
// magnetic dipole, ...). Written once; the physics lives in the evaluators (HOOMD's
// templated pair driver with tiny evaluator types is the model).
//
// Evaluator contract: a callable
//     eval(std::uint32_t i, std::uint32_t j, const vector& d, Real r)
// with d = minimum_image(x_i, x_j) = x_j - x_i (pointing from i to j) and r = |d| > 0, called
// only for pairs with r < cutoff (default: every pair in the list). Its return type selects what
// the driver accumulates:
//   - void                   the evaluator does its own bookkeeping (energies, statistics);
//   - vector                 F, the force on i exerted by j: force[i] += F, force[j] -= F;
//   - pair_force<Dim, Real>  F as above plus the torques on i and on j.
// Newton's third law therefore holds by construction (to the last bit) for forces. The evaluator
// reads whatever else it needs (radii, velocities, moments) through its own captures.
// Coincident points (r == 0) are skipped: no direction is defined, and the bad-input checks
// reject them at start.
//
// Threads: an evaluator that returns a force may be called on several threads at once (it must
// only read); the forces are then added in pair order on the calling thread, so the result has the
// bits of the serial loop for any thread count (ordered_pair_results). A void evaluator keeps its
// own books and always runs serially, in pair order.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

/// What a pair evaluator may return when it also exerts torques.
template <int Dim, class Real>
struct pair_force {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using angular_vector = typename particle_set<Dim, Real>::angular_vector;
  vector force;             ///< on i, exerted by j (j receives -force)
  angular_vector torque_i;  ///< on i
  angular_vector torque_j;  ///< on j
};

namespace detail {
template <class T>
struct is_pair_force : std::false_type {};
template <int Dim, class Real>
struct is_pair_force<pair_force<Dim, Real>> : std::true_type {};

/// pair_loop's threaded path: the evaluator on pair chunks, `add` in pair order. Out of line, so
/// that the serial loop compiles as it does alone (inlined, it made the 2D packing ~3 % slower).
template <class T, class Particles, class Fold, class Real, class Evaluator, class Add>
[[gnu::noinline]] void threaded_pair_loop(std::span<const index_pair> pairs, Particles& particles,
                                          const Fold& fold, Real cut2, Evaluator& eval, const Add& add) {
  const auto& x = particles.position;
  ordered_pair_results<T>(
      pairs.size(),
      [&](std::size_t k, T& out) MRFLUID_LAMBDA_INLINE {
        const auto d = fold.minimum_image(x[pairs[k].i], x[pairs[k].j]);
        const Real r2 = d.squaredNorm();
        if (!(r2 < cut2) || r2 == Real(0)) return false;
        out = eval(pairs[k].i, pairs[k].j, d, std::sqrt(r2));
        return true;
      },
      [&](std::size_t k, const T& f) MRFLUID_LAMBDA_INLINE { add(pairs[k], f); });
}
}  // namespace detail

/// Runs `eval` over every pair of `pairs` closer than `cutoff` and accumulates what it returns
/// into particles.force / particles.torque (see the contract above). `Particles` may be const
/// when the evaluator returns void.
template <class Particles, class Evaluator>
void pair_loop(std::span<const index_pair> pairs, Particles& particles,
               const periodic_box<std::remove_const_t<Particles>::dimension, typename Particles::real>& box,
               Evaluator&& eval,
               typename Particles::real cutoff = std::numeric_limits<typename Particles::real>::infinity()) {
  using P = std::remove_const_t<Particles>;
  using Real = typename P::real;
  constexpr int Dim = P::dimension;
  using vector = Eigen::Matrix<Real, Dim, 1>;
  static_assert(std::is_same_v<P, particle_set<Dim, Real>>, "pair_loop: particles must be a particle_set");
  using result = std::invoke_result_t<Evaluator&, std::uint32_t, std::uint32_t, const vector&, Real>;
  constexpr bool returns_void = std::is_void_v<result>;
  constexpr bool returns_force =
      std::is_convertible_v<result, vector> && !detail::is_pair_force<result>::value;
  constexpr bool returns_pair_force = detail::is_pair_force<std::remove_cvref_t<result>>::value;
  static_assert(returns_void || returns_force || returns_pair_force,
                "pair_loop: the evaluator must return void, a force vector or pair_force<Dim, Real>");
  static_assert(returns_void || !std::is_const_v<Particles>,
                "pair_loop: an evaluator that returns forces needs a non-const particle_set");

  const Real cut2 = cutoff * cutoff;  // inf * inf = inf: every pair
  const auto& x = particles.position;
  const detail::image_folder<Dim, Real> fold(box);
  using value_type =
      std::conditional_t<returns_void, char,
                         std::conditional_t<returns_force, vector, std::remove_cvref_t<result>>>;
  const auto add = [&particles](const index_pair& pr, const value_type& f) MRFLUID_LAMBDA_INLINE {
    if constexpr (returns_force) {
      particles.force[pr.i] += f;
      particles.force[pr.j] -= f;
    } else if constexpr (returns_pair_force) {
      particles.force[pr.i] += f.force;
      particles.force[pr.j] -= f.force;
      particles.torque[pr.i] += f.torque_i;
      particles.torque[pr.j] += f.torque_j;
    }
  };
  if (returns_void || chunk_count(pairs.size(), pairs_per_chunk) <= 1) {
    for (const index_pair& pr : pairs) {
      const vector d = fold.minimum_image(x[pr.i], x[pr.j]);
      const Real r2 = d.squaredNorm();
      if (!(r2 < cut2) || r2 == Real(0)) continue;
      if constexpr (returns_void) {
        eval(pr.i, pr.j, d, std::sqrt(r2));
      } else {
        add(pr, eval(pr.i, pr.j, d, std::sqrt(r2)));
      }
    }
    return;
  }
  if constexpr (!returns_void)
    detail::threaded_pair_loop<value_type>(pairs, particles, fold, cut2, eval, add);
}

}  // namespace mrfluid
