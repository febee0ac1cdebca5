// Velocity Verlet (kick-drift-kick), translational and rotational, with the diagonal damping of
// seed Eq. 2.1 (force -c v) treated so that damping alone decays like exp(-c t / m) to second
// order. Velocities are synchronous with positions after every step (unlike central_difference).
//
//   pre_force:   v_{n+1/2} = v_n + (dt / 2m) (F_n - c v_n);   x_{n+1} = x_n + dt v_{n+1/2}
//   (forces F_{n+1} at x_{n+1})
//   post_force:  v_{n+1} = (v_{n+1/2} + (dt / 2m) F_{n+1}) / (1 + c dt / 2m)
// The split follows waLBerla mesa_pd's VelocityVerletPreForceUpdate / PostForceUpdate. With
// c = 0 it is the symplectic, time-reversible Störmer-Verlet scheme.
#pragma once

#include <cstddef>
#include <type_traits>

#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

class velocity_verlet {
 public:
  struct params {};

  velocity_verlet() = default;
  explicit velocity_verlet(const params&) {}

  template <int Dim, class Real>
  void pre_force(particle_set<Dim, Real>& p, Real dt) noexcept {
    const std::size_t n = p.size();
    const Real h = Real(0.5) * dt;
    parallel_for(
        n,
        [&p, h, dt](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            open(p, i, h);
            p.position[i] += dt * p.velocity[i];
          }
        },
        particles_per_chunk);
  }

  /// The opening half kick of pre_force without the drift (the outer kick of collision
  /// sub-stepping, dem/collision_substepping.hpp): v += (dt / 2m)(F - c v), ω likewise.
  template <int Dim, class Real>
  void opening_kick(particle_set<Dim, Real>& p, Real dt) noexcept {
    const std::size_t n = p.size();
    const Real h = Real(0.5) * dt;
    parallel_for(
        n,
        [&p, h](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            open(p, i, h);
          }
        },
        particles_per_chunk);
  }

  template <int Dim, class Real>
  void post_force(particle_set<Dim, Real>& p, Real dt) noexcept {
    const std::size_t n = p.size();
    const Real h = Real(0.5) * dt;
    parallel_for(
        n,
        [&p, h](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            const Real a = h / p.mass[i];
            p.velocity[i] = divided<typename particle_set<Dim, Real>::vector>(p.velocity[i] + a * p.force[i],
                                                                              Real(1) + a * p.damping[i]);
            if (!spins(p, i)) continue;
            const Real b = h / p.inertia[i];
            p.omega[i] = divided<typename particle_set<Dim, Real>::angular_vector>(
                p.omega[i] + b * p.torque[i], Real(1) + b * p.angular_damping[i]);
          }
        },
        particles_per_chunk);
  }

  void reset() noexcept {}

 private:
  // v / s: none when s == 1 (undamped: the same bits), a vector by one division and a product per
  // component, a scalar by the division itself
  template <class T, class E, class Real>
  static T divided(const E& v, Real s) noexcept {
    if (s == Real(1)) return T(v);
    if constexpr (std::is_arithmetic_v<T>) {
      return v / s;
    } else {
      return T(v * (Real(1) / s));
    }
  }

  // Whether ω or the torque is non-zero: without either the angular update leaves ω at 0 (a
  // frictionless scene), and its division is skipped.
  template <int Dim, class Real>
  static bool spins(const particle_set<Dim, Real>& p, std::size_t i) noexcept {
    if constexpr (Dim == 2) {
      return p.omega[i] != Real(0) || p.torque[i] != Real(0);
    } else {
      return !(p.omega[i].array() == Real(0)).all() || !(p.torque[i].array() == Real(0)).all();
    }
  }

  // v += h (F - c v) / m, ω likewise: the opening half kick (h = dt / 2)
  template <int Dim, class Real>
  static void open(particle_set<Dim, Real>& p, std::size_t i, Real h) noexcept {
    p.velocity[i] += (p.force[i] - p.damping[i] * p.velocity[i]) * (h / p.mass[i]);
    if (spins(p, i)) p.omega[i] += (p.torque[i] - p.angular_damping[i] * p.omega[i]) * (h / p.inertia[i]);
  }
};

static_assert(Integrator<velocity_verlet, particle_set<2, double>>);
static_assert(Integrator<velocity_verlet, particle_set<3, float>>);

}  // namespace mrfluid
