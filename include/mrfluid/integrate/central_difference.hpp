// The damped central-difference scheme of seed Eqs. 2.2-2.9 (variable time steps, diagonal mass
// and damping matrices), translational and rotational. Velocities live at mid-steps: after a
// step from t_n to t_{n+1}, particles.velocity holds u'_{n+1/2} (and omega likewise).
//
// With Δt_{n+1} = dt of this step, Δt_n that of the previous step, Δt_{n+1/2} = (Δt_n + Δt_{n+1})/2
// (Eq. 2.5), and F_n the forces at t_n left by the previous force evaluation:
//     u'_{n+1/2} = [2m + c Δt_{n+1}]^{-1} [(2m - c Δt_n) u'_{n-1/2} + 2 Δt_{n+1/2} F_n]   (Eq. 2.6)
//     u_{n+1}    = u_n + Δt_{n+1} u'_{n+1/2}                                           (Eq. 2.7)
// then the driver evaluates F_{n+1} (Eq. 2.8). The starting step (Eq. 2.9) is
//     u'_{1/2} = u'_0 + m^{-1} (F_0 - c u'_0) Δt_1 / 2;
// the seed prints u_0 (the initial displacement) where the initial velocity u'_0 is meant: a
// typo, since a displacement cannot be added to a velocity (docs/theory.md).
//
// All of the update happens in pre_force (it needs the forces at t_n and the new Δt_{n+1});
// post_force only has nothing left to do. Note Eq. 2.3 as printed weights the mid-step velocities
// by the *adjacent* steps (the secant (u_{n+1} - u_{n-1}) / (2 Δt_{n+1/2})); that is what Eq. 2.6
// follows and what is implemented; it is second-order accurate for smoothly varying steps and
// exact leapfrog for constant ones.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "mrfluid/concepts/integrator.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

class central_difference {
 public:
  struct params {};

  central_difference() = default;
  explicit central_difference(const params&) {}

  template <int Dim, class Real>
  void pre_force(particle_set<Dim, Real>& p, Real dt) noexcept {
    const std::size_t n = p.size();
    const Real dt_prev = static_cast<Real>(previous_dt_);
    if (!started_) {
      // Eq. 2.9 (the steps captured by value: a captured reference could alias the stores)
      parallel_for(
          n,
          [&p, dt](std::size_t first, std::size_t last) {
            for (std::size_t i = first; i < last; ++i) {
              p.velocity[i] += (p.force[i] - p.damping[i] * p.velocity[i]) * (Real(0.5) * dt / p.mass[i]);
              p.position[i] += dt * p.velocity[i];
              p.omega[i] +=
                  (p.torque[i] - p.angular_damping[i] * p.omega[i]) * (Real(0.5) * dt / p.inertia[i]);
            }
          },
          particles_per_chunk);
    } else {
      const Real dt_half = Real(0.5) * (dt_prev + dt);  // Eq. 2.5
      // Eqs. 2.6, 2.7
      parallel_for(
          n,
          [&p, dt, dt_prev, dt_half](std::size_t first, std::size_t last) {
            for (std::size_t i = first; i < last; ++i) {
              const Real m2 = Real(2) * p.mass[i], c = p.damping[i];
              const Real inv = Real(1) / (m2 + c * dt);
              p.velocity[i] =
                  ((m2 - c * dt_prev) * inv) * p.velocity[i] + (Real(2) * dt_half * inv) * p.force[i];
              p.position[i] += dt * p.velocity[i];
              const Real j2 = Real(2) * p.inertia[i], cr = p.angular_damping[i];
              const Real inv_r = Real(1) / (j2 + cr * dt);
              p.omega[i] =
                  ((j2 - cr * dt_prev) * inv_r) * p.omega[i] + (Real(2) * dt_half * inv_r) * p.torque[i];
            }
          },
          particles_per_chunk);
    }
    started_ = true;
    previous_dt_ = static_cast<double>(dt);
  }

  template <int Dim, class Real>
  void post_force(particle_set<Dim, Real>&, Real) noexcept {}

  void reset() noexcept { started_ = false, previous_dt_ = 0; }

  /// Checkpoint hooks: the start-up flag and the previous step (Eq. 2.5 needs it).
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    w.add_scalar(prefix + "started", std::uint8_t{started_});
    w.add_scalar(prefix + "previous_dt", previous_dt_);
  }
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    const auto started = r.template scalar<std::uint8_t>(prefix + "started");
    const double previous_dt = r.template scalar<double>(prefix + "previous_dt");
    require(started <= 1, prefix + "started", int(started), "must be 0 or 1");
    require(previous_dt >= 0 && std::isfinite(previous_dt), prefix + "previous_dt", previous_dt,
            "must be non-negative and finite");
    started_ = started != 0;
    previous_dt_ = previous_dt;
  }

  [[nodiscard]] bool started() const noexcept { return started_; }
  /// Δt_n of the last step (0 before the first).
  [[nodiscard]] double previous_time_step() const noexcept { return previous_dt_; }

 private:
  bool started_ = false;
  double previous_dt_ = 0;
};

}  // namespace mrfluid
