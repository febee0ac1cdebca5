// Fixed dipole model (seed Sec. 2.5.1): every particle carries its isolated moment
// m_i = C_p,i H0 (Eq. 2.15), and pairs closer than the cutoff r_c (default 4 R, Eq. 2.21) attract
// or repel by the point-dipole force F = grad(m_2 . B_1) (Eqs. 2.18-2.20, dipole.hpp).
//
// Satisfies MagneticModel (concepts/magnetic_model.hpp). Magnetic torques are not applied: an
// isolated isotropic sphere is magnetized along the local field and feels none; in the fixed
// approximation m is along H0 rather than the local field, and the seed ignores the torque too.
// The pair force is cut off sharply at r_c (no shift; the truncation error is in docs/magnetism.md)
// unless params.switch_start < 1 switches it off smoothly before r_c.
#pragma once

#include <span>

#include "mrfluid/concepts/magnetic_model.hpp"
#include "mrfluid/magnetic/dipole_forces.hpp"
#include "mrfluid/magnetic/magnetic_properties.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
class fixed_dipole {
 public:
  static constexpr int dimension = Dim;
  using real = Real;
  using particles_type = particle_set<Dim, Real>;
  using box_type = periodic_box<Dim, Real>;

  /// magnetics and cutoff (magnetic_model_params, dipole_forces.hpp), and where a smooth switch
  /// begins: pairs between switch_start * r_c and r_c are switched off smoothly
  /// (dipole::smooth_switch; forces the gradient of the switched energy); 1, the default, is the
  /// seed's sharp cutoff.
  struct params : magnetic_model_params<Dim, Real> {
    Real switch_start = 1;
  };

  fixed_dipole() { prm_.magnetic.validate(); }
  explicit fixed_dipole(const params& prm) : prm_(prm) {
    prm_.validate("fixed_dipole");
    detail::require_switch_start("fixed_dipole", prm_.switch_start);
  }

  [[nodiscard]] const params& parameters() const noexcept { return prm_; }
  [[nodiscard]] Real cutoff(const particles_type& p) const { return prm_.cutoff_for(p); }

  /// m_i = C_p,i H0.
  magnetic_report update_moments(particles_type& p, const box_type& box, std::span<const index_pair>) {
    detail::require_cutoff_fits(box, cutoff(p));
    for (std::size_t i = 0; i < p.size(); ++i) p.moment[i] = prm_.magnetic.primary_moment(p.radius[i]);
    return {};
  }

  /// Adds the pair forces of the current moments to p.force.
  void accumulate_forces(particles_type& p, const box_type& box, std::span<const index_pair> pairs) const {
    detail::accumulate_dipole_forces(prm_.magnetic.mu_f, p, box, pairs, cutoff(p), prm_.switch_start);
  }

  /// Sum over pairs within r_c of -mu_f m_j . H_i(r_ij) [J]; the forces are minus its gradient.
  [[nodiscard]] Real energy(const particles_type& p, const box_type& box,
                            std::span<const index_pair> pairs) const {
    return detail::dipole_energy(prm_.magnetic.mu_f, p, box, pairs, cutoff(p), prm_.switch_start);
  }

 private:
  params prm_{};
};

}  // namespace mrfluid
