// Linear spring-dashpot normal contact (Cundall & Strack 1979):
//     F = k δ + c δ',   c = 2 ζ sqrt(k m*),   ζ = -ln e / sqrt(π² + ln² e) (restitution.hpp),
// i.e. the damped oscillator m* δ'' + c δ' + k δ = 0 with ω0 = sqrt(k/m*), ω_d = ω0 sqrt(1-ζ²).
// Rule used: the contact lasts while δ > 0 and the force is not clipped, so the contact time is
// t_c = π/ω_d and the restitution coefficient is exactly e = exp(-π ζ / sqrt(1 - ζ²)).
// A flat wall: m* = m_particle (infinite wall mass).
#pragma once

#include <cmath>
#include <numbers>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/dem/contact/restitution.hpp"

namespace mrfluid {

template <class Real = double>
class linear_spring_dashpot {
 public:
  using real = Real;

  struct params {
    Real stiffness;        ///< k > 0 [N/m]
    Real restitution = 1;  ///< e in (0, 1]; 1 is elastic
  };

  explicit linear_spring_dashpot(const params& p) : k_(p.stiffness) {
    require(p.stiffness > Real(0) && std::isfinite(p.stiffness), "linear_spring_dashpot.stiffness",
            p.stiffness, "must be positive and finite");
    zeta_ = damping_ratio_for_restitution(p.restitution, "linear_spring_dashpot.restitution");
  }

  [[nodiscard]] Real spring_stiffness() const noexcept { return k_; }
  [[nodiscard]] Real damping_ratio() const noexcept { return zeta_; }

  [[nodiscard]] Real normal_force(const contact_geometry<Real>& g) const noexcept {
    return k_ * g.overlap + damping(g) * g.approach_rate;
  }
  [[nodiscard]] Real elastic_energy(const contact_geometry<Real>& g) const noexcept {
    return Real(0.5) * k_ * g.overlap * g.overlap;
  }
  [[nodiscard]] Real stiffness(const contact_geometry<Real>&) const noexcept { return k_; }
  [[nodiscard]] Real damping(const contact_geometry<Real>& g) const noexcept {
    return zeta_ > Real(0) ? Real(2) * zeta_ * std::sqrt(k_ * g.effective_mass) : Real(0);
  }

  // ---- analytic results (the damped linear oscillator) ----
  [[nodiscard]] Real contact_time(Real effective_mass) const noexcept {
    return pi / (std::sqrt(k_ / effective_mass) * std::sqrt(Real(1) - zeta_ * zeta_));
  }
  [[nodiscard]] Real restitution() const noexcept {
    return std::exp(-pi * zeta_ / std::sqrt(Real(1) - zeta_ * zeta_));
  }

 private:
  static constexpr Real pi = std::numbers::pi_v<Real>;
  Real k_{};
  Real zeta_{};
};

}  // namespace mrfluid
