// Overdamped (Brownian-dynamics-without-noise, inertialess) integrator: at Re << 1 and for
// particle relaxation times m / gamma far below the time scale of interest (35 ns for the seed's
// particles against milliseconds of chain formation) the velocity is the force over the drag
// coefficient,
//     v = F / gamma(R),   omega = T / gamma_r(R),   x(t + dt) = x(t) + dt v     (explicit Euler),
// with gamma from a LinearDrag policy (hydrodynamics/stokes_drag.hpp by default). F is every force but
// the drag (contact + magnetic): the drag is in gamma, so the drag policy must NOT also add its
// force. Masses and inertias are not used; velocities are set so kinetic-energy observers work.
//
// Satisfies the Integrator concept (concepts/integrator.hpp): nothing in pre_force, the move in
// post_force. Stability of explicit Euler: dt < 2 gamma / k for the stiffest spring k acting on
// a particle (contact stiffness dF/d(delta)); critical_time_step() gives 2 gamma / k.
#pragma once

#include <cmath>

#include "mrfluid/concepts/hydrodynamics.hpp"
#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/hydrodynamics/stokes_drag.hpp"

namespace mrfluid {

template <LinearDrag Drag = stokes_drag<double>>
class overdamped {
 public:
  using real = typename Drag::real;
  overdamped() = default;
  explicit overdamped(const Drag& drag) : drag_(drag) {}

  [[nodiscard]] const Drag& drag() const noexcept { return drag_; }

  template <class Particles>
  void pre_force(Particles&, typename Particles::real) {}

  template <class Particles>
  void post_force(Particles& p, typename Particles::real dt) {
    parallel_for(
        p.size(),
        [&p, dt, this](std::size_t first, std::size_t last) {
          for (std::size_t i = first; i < last; ++i) {
            const real R = p.radius[i];
            p.velocity[i] = p.force[i] / drag_.translational_coefficient(R);
            p.position[i] += dt * p.velocity[i];
            p.omega[i] = p.torque[i] / drag_.rotational_coefficient(R);
          }
        },
        particles_per_chunk);
  }

  void reset() {}

  /// 2 gamma / k: the explicit-Euler limit for a particle of radius R on a spring of stiffness k.
  [[nodiscard]] real critical_time_step(real R, real k) const {
    return real(2) * drag_.translational_coefficient(R) / k;
  }

 private:
  Drag drag_{};
};

}  // namespace mrfluid
