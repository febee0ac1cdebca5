// Tangential (sliding) contact models, the second part of a frictional law
// (dem/contact/frictional.hpp): a spring on the tangential displacement ξ at the contact point, a
// dashpot on the tangential velocity v_t and the Coulomb limit,
//     F_t = -k_t ξ - γ_t v_t,   |F_t| <= μ F_n.
// A model gives k_t, γ_t and μ for the contact's normal problem; frictional<> does the rest.
//
// - mindlin_tangential: Hertz-Mindlin in the no-slip form of LIGGGHTS and EDEM (Mindlin 1949;
//   Di Renzo & Di Maio, Chem. Eng. Sci. 59:525, 2004):
//       k_t = 8 G* sqrt(R* δ),   1/G* = (2 - ν_1)/G_1 + (2 - ν_2)/G_2,   G = E / (2 (1 + ν)),
//       γ_t = 2 sqrt(5/6) ζ_t sqrt(m* k_t)   (the Tsuji form of the Hertz normal damping).
//   The force is k_t(δ) times the total displacement (not the Mindlin-Deresiewicz increments), as
//   in those codes and in the benchmarks of Chung & Ooi (Granular Matter 13:643, 2011).
// - linear_tangential: Cundall & Strack (Geotechnique 29:47, 1979): k_t constant,
//       γ_t = 2 ζ_t sqrt(m* k_t).
#pragma once

#include <cmath>
#include <string>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"

namespace mrfluid {

namespace detail {
template <class Real>
void check_friction(Real mu, Real zeta, const std::string& prefix) {
  require(mu >= Real(0) && std::isfinite(mu), prefix + "friction", mu, "must be non-negative and finite");
  require(zeta >= Real(0) && std::isfinite(zeta), prefix + "damping_ratio", zeta,
          "must be non-negative and finite");
}
}  // namespace detail

template <class Real = double>
class mindlin_tangential {
 public:
  using real = Real;

  /// One elastic material (as hertz::params) and the friction coefficient of the contact.
  struct params {
    Real youngs_modulus;     ///< E > 0 [Pa]; +infinity for a rigid wall
    Real poisson_ratio;      ///< ν in (-1, 0.5)
    Real friction;           ///< Coulomb coefficient μ >= 0
    Real damping_ratio = 0;  ///< ζ_t >= 0 of the tangential dashpot
  };

  explicit mindlin_tangential(const params& p) : mindlin_tangential(p, p) {}
  /// Material a (the particle: its μ and ζ_t are used) against material b (the other body).
  mindlin_tangential(const params& a, const params& b) : mu_(a.friction), zeta_(a.damping_ratio) {
    check(a, "mindlin_tangential.");
    check(b, "mindlin_tangential.other.");
    const auto compliance = [](const params& m) {
      const Real g = m.youngs_modulus / (Real(2) * (Real(1) + m.poisson_ratio));
      return (Real(2) - m.poisson_ratio) / g;
    };
    shear_modulus_ = Real(1) / (compliance(a) + compliance(b));
    require(std::isfinite(shear_modulus_), "mindlin_tangential.effective_shear_modulus", shear_modulus_,
            "must be finite (at most one of the two bodies may be rigid)");
  }

  [[nodiscard]] Real effective_shear_modulus() const noexcept { return shear_modulus_; }
  [[nodiscard]] Real friction() const noexcept { return mu_; }
  [[nodiscard]] Real damping_ratio() const noexcept { return zeta_; }

  /// k_t = 8 G* sqrt(R* δ).
  [[nodiscard]] MRFLUID_ALWAYS_INLINE Real stiffness(const contact_geometry<Real>& g) const noexcept {
    return Real(8) * shear_modulus_ * std::sqrt(g.effective_radius * g.overlap);
  }
  /// γ_t = 2 sqrt(5/6) ζ_t sqrt(m* k_t).
  [[nodiscard]] Real damping(const contact_geometry<Real>& g) const noexcept {
    return zeta_ > Real(0) ? Real(1.8257418583505537115L) * zeta_ * std::sqrt(g.effective_mass * stiffness(g))
                           : Real(0);
  }

 private:
  static void check(const params& p, const char* prefix) {
    const std::string pre(prefix);
    require(p.youngs_modulus > Real(0), pre + "youngs_modulus", p.youngs_modulus, "must be positive");
    require(p.poisson_ratio > Real(-1) && p.poisson_ratio < Real(0.5), pre + "poisson_ratio", p.poisson_ratio,
            "must lie in (-1, 0.5)");
    detail::check_friction(p.friction, p.damping_ratio, pre);
  }

  Real shear_modulus_{};
  Real mu_{};
  Real zeta_{};
};

template <class Real = double>
class linear_tangential {
 public:
  using real = Real;

  struct params {
    Real stiffness;          ///< k_t > 0 [N/m]
    Real friction;           ///< Coulomb coefficient μ >= 0
    Real damping_ratio = 0;  ///< ζ_t >= 0 of the tangential dashpot
  };

  explicit linear_tangential(const params& p) : k_(p.stiffness), mu_(p.friction), zeta_(p.damping_ratio) {
    require(p.stiffness > Real(0) && std::isfinite(p.stiffness), "linear_tangential.stiffness", p.stiffness,
            "must be positive and finite");
    detail::check_friction(p.friction, p.damping_ratio, "linear_tangential.");
  }

  [[nodiscard]] Real friction() const noexcept { return mu_; }
  [[nodiscard]] Real damping_ratio() const noexcept { return zeta_; }
  [[nodiscard]] Real stiffness(const contact_geometry<Real>&) const noexcept { return k_; }
  /// γ_t = 2 ζ_t sqrt(m* k_t).
  [[nodiscard]] Real damping(const contact_geometry<Real>& g) const noexcept {
    return zeta_ > Real(0) ? Real(2) * zeta_ * std::sqrt(g.effective_mass * k_) : Real(0);
  }

 private:
  Real k_{};
  Real mu_{};
  Real zeta_{};
};

}  // namespace mrfluid
