// Hertz normal contact between elastic spheres (seed Eqs. 2.11-2.13; Johnson 1985, Ch. 4):
//     F_el = k_n δ^{3/2},   k_n = (4/3) E* sqrt(R*),
//     1/R* = 1/R_1 + 1/R_2,   1/E* = (1 - ν_1²)/E_1 + (1 - ν_2²)/E_2.
// A flat wall is a sphere of infinite radius (R* = R_particle) and infinite mass; a rigid wall
// has E_wall = +infinity (allowed).
//
// Optional normal viscous damping (off by default; the seed uses none): the Tsuji et al. (1992)
// form used by LIGGGHTS' hertz model,
//     F_d = c(δ) δ',   c(δ) = 2 sqrt(5/6) ζ sqrt(m* S_n(δ)),   S_n = dF_el/dδ = 2 E* sqrt(R* δ),
// with ζ = -ln e / sqrt(π² + ln² e) for a target restitution e. This makes the restitution
// coefficient independent of the impact velocity (the damped Hertz problem is scale-free); it is
// not an exact identity for Hertz (it is for the linear law); how close the measured e comes to
// the target is in docs/dem.md (tests/validation/dem/test_collisions.cpp). The total normal
// force F_el + F_d is not clipped: the contact ends when the overlap returns to zero (docs/dem.md).
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/dem/contact/restitution.hpp"

namespace mrfluid {

template <class Real = double>
class hertz {
 public:
  using real = Real;

  /// One elastic material (particles, or the wall) plus the optional damping ratio.
  struct params {
    Real youngs_modulus;     ///< E > 0 [Pa]; +infinity for a rigid wall
    Real poisson_ratio;      ///< ν in (-1, 0.5)
    Real damping_ratio = 0;  ///< ζ >= 0 of the optional Tsuji damping (0: elastic, as the seed)
  };

  /// Contact between two bodies of the same material.
  explicit hertz(const params& p) : hertz(p, p) {}

  /// Contact between material a (the particle: its damping ratio is used) and material b (the
  /// other particle or the wall).
  hertz(const params& a, const params& b) : damping_ratio_(a.damping_ratio) {
    check(a, "hertz.");
    check(b, "hertz.other.");
    effective_modulus_ = Real(1) / ((Real(1) - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                                    (Real(1) - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
    require(std::isfinite(effective_modulus_), "hertz.effective_modulus", effective_modulus_,
            "must be finite (at most one of the two bodies may be rigid)");
  }

  /// Restitution coefficient e in (0, 1] -> the damping ratio ζ = -ln e / sqrt(π² + ln² e).
  /// (dem/contact/restitution.hpp; kept here so that a scene can ask the law it uses).
  [[nodiscard]] static Real damping_ratio_for_restitution(Real e) {
    return mrfluid::damping_ratio_for_restitution(e, "restitution");
  }

  [[nodiscard]] Real effective_modulus() const noexcept { return effective_modulus_; }
  [[nodiscard]] Real damping_ratio() const noexcept { return damping_ratio_; }

  /// k_n of Eq. 2.13.
  [[nodiscard]] Real penalty_coefficient(Real effective_radius) const noexcept {
    return Real(4) / Real(3) * effective_modulus_ * std::sqrt(effective_radius);
  }

  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real normal_force(const contact_geometry<Real>& g) const noexcept {
    const Real root = std::sqrt(g.effective_radius * g.overlap);         // sqrt(R* δ)
    Real f = Real(4) / Real(3) * effective_modulus_ * g.overlap * root;  // k_n δ^{3/2}
    if (damping_ratio_ > Real(0)) {
      f += damping_coefficient(g.effective_mass, Real(2) * effective_modulus_ * root) * g.approach_rate;
    }
    return f;
  }

  /// (2/5) k_n δ^{5/2}.
  [[nodiscard]] Real elastic_energy(const contact_geometry<Real>& g) const noexcept {
    return Real(8) / Real(15) * effective_modulus_ * std::sqrt(g.effective_radius) * g.overlap * g.overlap *
           std::sqrt(g.overlap);
  }

  /// S_n = 2 E* sqrt(R* δ).
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real stiffness(const contact_geometry<Real>& g) const noexcept {
    return Real(2) * effective_modulus_ * std::sqrt(g.effective_radius * g.overlap);
  }

  [[nodiscard]] Real damping(const contact_geometry<Real>& g) const noexcept {
    return damping_coefficient(g.effective_mass, stiffness(g));
  }

  // ---- analytic results of the undamped head-on impact (Johnson, Contact Mechanics, 1985) ----
  /// δ_max = (15 m* v0² / (16 E* sqrt(R*)))^{2/5}.
  [[nodiscard]] Real max_overlap(Real impact_speed, Real effective_radius, Real effective_mass) const {
    return std::pow(Real(15) * effective_mass * impact_speed * impact_speed /
                        (Real(16) * effective_modulus_ * std::sqrt(effective_radius)),
                    Real(2) / Real(5));
  }
  /// t_c = 2.94328 δ_max / v0 (= 2.86827 (m*² / (R* E*² v0))^{1/5}).
  [[nodiscard]] Real contact_time(Real impact_speed, Real effective_radius, Real effective_mass) const {
    return Real(2.9432800) * max_overlap(impact_speed, effective_radius, effective_mass) / impact_speed;
  }

 private:
  [[nodiscard]] Real damping_coefficient(Real m, Real s) const noexcept {
    // 2 sqrt(5/6) ζ sqrt(m S_n)
    return damping_ratio_ > Real(0) ? Real(1.8257418583505537115L) * damping_ratio_ * std::sqrt(m * s)
                                    : Real(0);
  }
  static void check(const params& p, const char* prefix) {
    const std::string pre(prefix);
    require(p.youngs_modulus > Real(0), pre + "youngs_modulus", p.youngs_modulus, "must be positive");
    require(p.poisson_ratio > Real(-1) && p.poisson_ratio < Real(0.5), pre + "poisson_ratio", p.poisson_ratio,
            "must lie in (-1, 0.5)");
    require(p.damping_ratio >= Real(0) && std::isfinite(p.damping_ratio), pre + "damping_ratio",
            p.damping_ratio, "must be non-negative and finite");
  }

  Real effective_modulus_{};
  Real damping_ratio_{};
};

}  // namespace mrfluid
