// Rolling resistance, the optional third part of a frictional law (dem/contact/frictional.hpp).
//
// - no_rolling_resistance: none (the default; costs nothing).
// - elastic_plastic_rolling: the elastic-plastic spring-dashpot model, "type C" of Ai, Chen, Rotter
//   & Ooi (Powder Technol. 206:269, 2011), the one they recommend for static and dynamic
//   problems alike: a spring on the relative rolling angle θ (increment (ω_i - ω_j) Δt, the
//   twisting part along n left out in 3D), a dashpot, and a plastic limit,
//       M_r = -k_r θ - C_r θ',   |M_r| <= M_max = μ_r R* F_n,
//       k_r = 2.25 μ_r² R*² k_n   (Iwashita & Oda 1998, as in Ai et al.; k_n the normal tangent
//                                  stiffness at the contact's overlap),
//       C_r = 2 ζ_r sqrt(I_r k_r),  I_r = (2/5) m* R*² (the rolling inertia of the contact).
//   At the limit the dashpot is off (Ai et al.'s f = 0). R* is the rolling radius.
#pragma once

#include <cmath>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/core/errors.hpp"

namespace mrfluid {

struct no_rolling_resistance {
  static constexpr bool enabled = false;
  struct params {};
  no_rolling_resistance() = default;
  explicit no_rolling_resistance(const params&) {}
};

template <class Real = double>
class elastic_plastic_rolling {
 public:
  static constexpr bool enabled = true;
  using real = Real;

  struct params {
    Real coefficient;        ///< μ_r >= 0, the rolling friction coefficient (M_max = μ_r R* F_n)
    Real damping_ratio = 0;  ///< ζ_r >= 0 of the rolling dashpot
  };

  explicit elastic_plastic_rolling(const params& p) : mu_r_(p.coefficient), zeta_(p.damping_ratio) {
    require(p.coefficient >= Real(0) && std::isfinite(p.coefficient), "elastic_plastic_rolling.coefficient",
            p.coefficient, "must be non-negative and finite");
    require(p.damping_ratio >= Real(0) && std::isfinite(p.damping_ratio),
            "elastic_plastic_rolling.damping_ratio", p.damping_ratio, "must be non-negative and finite");
  }

  [[nodiscard]] Real coefficient() const noexcept { return mu_r_; }
  /// k_r = 2.25 μ_r² R*² k_n.
  [[nodiscard]] Real stiffness(const contact_geometry<Real>& g, Real normal_stiffness) const noexcept {
    return Real(2.25) * mu_r_ * mu_r_ * g.effective_radius * g.effective_radius * normal_stiffness;
  }
  /// I_r = (2/5) m* R*².
  [[nodiscard]] static Real inertia(const contact_geometry<Real>& g) noexcept {
    return Real(0.4) * g.effective_mass * g.effective_radius * g.effective_radius;
  }
  /// C_r = 2 ζ_r sqrt(I_r k_r).
  [[nodiscard]] Real damping(const contact_geometry<Real>& g, Real rolling_stiffness) const noexcept {
    return zeta_ > Real(0) ? Real(2) * zeta_ * std::sqrt(inertia(g) * rolling_stiffness) : Real(0);
  }
  /// M_max = μ_r R* F_n (F_n clipped at 0).
  [[nodiscard]] Real limit(const contact_geometry<Real>& g, Real normal_force) const noexcept {
    return mu_r_ * g.effective_radius * (normal_force > Real(0) ? normal_force : Real(0));
  }

 private:
  Real mu_r_{};
  Real zeta_{};
};

}  // namespace mrfluid
