// A frictional contact law: a normal law (hertz, linear_spring_dashpot), a tangential model
// (dem/contact/tangential.hpp) and optionally rolling resistance
// (dem/contact/rolling_resistance.hpp), composed at compile time:
//
//     frictional<hertz<>, mindlin_tangential<>>                              Hertz-Mindlin
//     frictional<linear_spring_dashpot<>, linear_tangential<>>               Cundall-Strack
//     frictional<hertz<>, mindlin_tangential<>, elastic_plastic_rolling<>>   with rolling resistance
//
// It is a ContactLaw for its normal part (so the critical step, energies and every normal-only
// tool keep working) and a FrictionalContactLaw (concepts/contact_law.hpp): for one contact, with
// n the unit normal from body i to body j and v_c the velocity of i relative to j at the contact
// point, one step of length Δt does
//
//     ξ  <- ξ rotated into the current tangent plane (|ξ| kept) + v_t Δt,   v_t = v_c - (v_c·n) n
//     F_t = -k_t ξ - γ_t v_t;  if |F_t| > μ F_n:  F_t <- μ F_n F_t/|F_t|,  ξ <- -(F_t + γ_t v_t)/k_t
//
// (the spring is reset to what the Coulomb force holds, as LAMMPS `pair granular` and LIGGGHTS
// do; the energy μ F_n |Δξ| the slip dissipates is returned as slip_work), and the same with the
// rolling angle θ and torque when rolling resistance is on. The force on i is -F_n n + F_t, the
// torques are l_i n × F_t (+ M_r) on i and l_j n × F_t (- M_r) on j: with l_i + l_j = |x_j - x_i|
// (the drivers take the contact point in the middle of the overlap) the pair conserves angular
// momentum to round-off.
//
// Critical step: the tangential spring acts on the contact point, whose effective mass for solid
// spheres is (2/7) m* (translation plus rotation of both bodies with lever arm R: 1/m* + R²/I_i +
// R²/I_j = (7/2)/m* for I = (2/5) m R²), so the law's critical step is the smallest of the normal
// one, (2/ω)(sqrt(1+ζ²) - ζ) with ω² = k_t / ((2/7) m*), and the rolling one (k_r on I_r).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "mrfluid/concepts/contact_law.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/dem/contact/critical_time_step.hpp"
#include "mrfluid/dem/contact/rolling_resistance.hpp"
#include "mrfluid/dem/contact/tangential.hpp"

namespace mrfluid {

namespace detail {

/// ω × r (2D: ω is the z-component).
template <class Real, int Dim>
[[nodiscard]] inline Eigen::Matrix<Real, Dim, 1> cross(
    const std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>& w,
    const Eigen::Matrix<Real, Dim, 1>& r) noexcept {
  if constexpr (Dim == 2) {
    return {-w * r[1], w * r[0]};
  } else {
    return w.cross(r);
  }
}

/// r × f (2D: its z-component).
template <class Real, int Dim>
[[nodiscard]] inline std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>> moment(
    const Eigen::Matrix<Real, Dim, 1>& r, const Eigen::Matrix<Real, Dim, 1>& f) noexcept {
  if constexpr (Dim == 2) {
    return r[0] * f[1] - r[1] * f[0];
  } else {
    return r.cross(f);
  }
}

template <class T>
[[nodiscard]] inline auto squared_norm(const T& v) noexcept {
  if constexpr (std::is_floating_point_v<T>) {
    return v * v;
  } else {
    return v.squaredNorm();
  }
}

/// v with its component along n removed and rescaled to |v| (a spring carried into the rotated
/// contact frame keeps its length; LAMMPS and LIGGGHTS do the same).
// Only a spring that has left the plane by more than 1e-10 of its length is rotated (as LAMMPS
// `pair granular` does). The length ratio is sqrt(|v|² / (|v|² - a²)) = (1 - x)^(-1/2), a = v·n,
// x = a² / |v|²: for the small turns of one step (x < 1e-6) its series 1 + x/2 + 3x²/8 is exact
// to round-off (the next term, 5x³/16, is below 1e-18), and saves the square root.
template <class V>
[[nodiscard]] MRFLUID_ALWAYS_INLINE V in_tangent_plane(const V& v, const V& n) noexcept {
  using Real = typename V::Scalar;
  const Real along = v.dot(n), before = v.squaredNorm();
  const Real along2 = along * along;
  if (!(along2 > Real(1e-20) * before)) return v;
  const V t = v - along * n;
  if (along2 < Real(1e-6) * before) {
    const Real x = along2 / before;
    return t * (Real(1) + x * (Real(0.5) + Real(0.375) * x));
  }
  const Real after = t.squaredNorm();
  return after > Real(0) ? V(t * std::sqrt(before / after)) : V(V::Zero());
}

/// The rolling part of a relative rotation: 3D without its twisting component along n (the
/// rolling spring rotated into the current frame like ξ); 2D: all of it.
template <class Real, int Dim>
[[nodiscard]] inline std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>> rolling_part(
    const std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>& w,
    const Eigen::Matrix<Real, Dim, 1>& n) noexcept {
  if constexpr (Dim == 2) {
    return w;
  } else {
    return w - w.dot(n) * n;
  }
}

}  // namespace detail

template <ContactLaw Normal, class Tangential, class Rolling = no_rolling_resistance>
class frictional {
 public:
  using real = typename Normal::real;
  using normal_law = Normal;
  using tangential_model = Tangential;
  using rolling_model = Rolling;
  static constexpr bool has_rolling_resistance = Rolling::enabled;

  /// One material: the three parts' parameters.
  struct params {
    typename Normal::params normal;
    typename Tangential::params tangential;
    typename Rolling::params rolling{};
  };

  explicit frictional(const params& p) : normal_(p.normal), tangential_(p.tangential), rolling_(p.rolling) {}
  /// From built parts (e.g. the particle-wall pair of materials: hertz(a, b), mindlin_tangential(a, b)).
  frictional(Normal normal, Tangential tangential, Rolling rolling = Rolling{})
      : normal_(std::move(normal)), tangential_(std::move(tangential)), rolling_(std::move(rolling)) {}

  [[nodiscard]] const Normal& normal() const noexcept { return normal_; }
  [[nodiscard]] const Tangential& tangential() const noexcept { return tangential_; }
  [[nodiscard]] const Rolling& rolling() const noexcept { return rolling_; }

  // ---- ContactLaw: the normal part -----------------------------------------------------------------
  [[nodiscard]] real normal_force(const contact_geometry<real>& g) const noexcept {
    return normal_.normal_force(g);
  }
  [[nodiscard]] real elastic_energy(const contact_geometry<real>& g) const noexcept {
    return normal_.elastic_energy(g);
  }
  [[nodiscard]] real stiffness(const contact_geometry<real>& g) const noexcept {
    return normal_.stiffness(g);
  }
  [[nodiscard]] real damping(const contact_geometry<real>& g) const noexcept { return normal_.damping(g); }

  // ---- FrictionalContactLaw ------------------------------------------------------------------------
  /// One step of the contact (see the file comment): updates the springs, returns force and torques.
  template <int Dim>
  [[nodiscard]] MRFLUID_ALWAYS_INLINE contact_response<Dim, real> respond(const contact_state<Dim, real>& c,
                                                                          contact_spring<Dim, real>& s,
                                                                          real dt) const noexcept {
    using vector = Eigen::Matrix<real, Dim, 1>;
    const contact_geometry<real>& g = c.normal_problem;
    const vector& n = c.normal;
    const real fn = normal_.normal_force(g);
    const real fn_pos = fn > real(0) ? fn : real(0);

    const vector vt = c.contact_velocity - c.contact_velocity.dot(n) * n;
    vector xi = detail::in_tangent_plane(s.tangential, n) + dt * vt;
    const real kt = tangential_.stiffness(g), gt = tangential_.damping(g);
    vector ft = -kt * xi - gt * vt;
    const real limit = tangential_.friction() * fn_pos;
    real work(0);
    const real ft2 = ft.squaredNorm();
    if (ft2 > limit * limit) {  // then ft2 > 0
      ft *= limit / std::sqrt(ft2);
      const vector held = -(ft + gt * vt) / kt;
      work = limit * (xi - held).norm();
      xi = held;
    }
    s.tangential = xi;
    contact_response<Dim, real> r{-fn * n + ft, detail::moment<real, Dim>(c.lever_i * n, ft),
                                  detail::moment<real, Dim>(c.lever_j * n, ft), work};

    if constexpr (Rolling::enabled) {
      using angular = typename contact_spring<Dim, real>::angular_vector;
      const angular w = detail::rolling_part<real, Dim>(c.relative_rotation, n);
      angular theta;
      if constexpr (Dim == 2) {
        theta = s.rolling + dt * w;
      } else {
        theta = detail::in_tangent_plane(s.rolling, n) + dt * w;
      }
      const real kr = rolling_.stiffness(g, normal_.stiffness(g));
      const real cr = rolling_.damping(g, kr);
      angular m = -kr * theta - cr * w;
      const real m_max = rolling_.limit(g, fn);
      const real m2 = detail::squared_norm(m);
      if (m2 > m_max * m_max) {  // at the limit the dashpot is off (Ai et al.'s f = 0)
        m *= m_max / std::sqrt(m2);
        const angular held = -m / kr;
        r.slip_work += m_max * std::sqrt(detail::squared_norm(angular(theta - held)));
        theta = held;
      }
      s.rolling = theta;
      r.torque_i += m;
      r.torque_j -= m;
    }
    return r;
  }

  /// Energy stored in the springs of one contact: k_t |ξ|² / 2 (+ k_r |θ|² / 2).
  template <int Dim>
  [[nodiscard]] real spring_energy(const contact_geometry<real>& g,
                                   const contact_spring<Dim, real>& s) const noexcept {
    real e = real(0.5) * tangential_.stiffness(g) * s.tangential.squaredNorm();
    if constexpr (Rolling::enabled) {
      e += real(0.5) * rolling_.stiffness(g, normal_.stiffness(g)) * detail::squared_norm(s.rolling);
    }
    return e;
  }

  /// The smallest of the normal, tangential and rolling critical steps (see the file comment).
  [[nodiscard]] real critical_time_step(const contact_geometry<real>& g) const {
    const real m = g.effective_mass;
    real dt = mrfluid::critical_time_step(normal_.stiffness(g), m, normal_.damping(g));
    dt = std::min(dt, mrfluid::critical_time_step(tangential_.stiffness(g), real(2) / real(7) * m,
                                                  tangential_.damping(g)));
    if constexpr (Rolling::enabled) {
      const real kr = rolling_.stiffness(g, normal_.stiffness(g));
      if (kr > real(0)) {
        dt = std::min(dt, mrfluid::critical_time_step(kr, Rolling::inertia(g), rolling_.damping(g, kr)));
      }
    }
    return dt;
  }

 private:
  Normal normal_;
  Tangential tangential_;
  [[no_unique_address]] Rolling rolling_;
};

}  // namespace mrfluid
