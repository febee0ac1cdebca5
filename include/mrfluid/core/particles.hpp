// Particle storage in structure-of-arrays form: one std::vector per quantity, Eigen fixed-size
// vectors for the per-particle vectors, so hot loops stream through contiguous memory.
//
// In a 2D (monolayer) scene the particles are spheres whose centres move in the plane (as in the
// seed paper): mass and moment of inertia are those of a sphere, the angular velocity is the
// scalar z-component.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

template <int Dim, class Real = double>
class particle_set {
 public:
  static_assert(Dim == 2 || Dim == 3, "particle_set: dimension must be 2 or 3");
  static constexpr int dimension = Dim;
  using real = Real;
  using vector = Eigen::Matrix<Real, Dim, 1>;
  /// Angular velocity and torque: the z-component in 2D, a 3-vector in 3D.
  using angular_vector = std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>;

  std::vector<vector> position;
  std::vector<vector> velocity;
  std::vector<angular_vector> omega;
  std::vector<vector> force;
  std::vector<angular_vector> torque;
  std::vector<vector> moment;  ///< magnetic dipole moment [A m^2]
  std::vector<Real> radius;
  std::vector<Real> mass;
  std::vector<Real> inertia;  ///< moment of inertia of a solid sphere, 2/5 m R^2
  /// Translational damping c of the diagonal damping matrix C_d of seed Eq. 2.1 [kg/s]
  /// (force -c v); 0 by default.
  std::vector<Real> damping;
  /// Rotational damping [kg m^2/s] (torque -c_r ω); 0 by default.
  std::vector<Real> angular_damping;

  [[nodiscard]] std::size_t size() const noexcept { return position.size(); }
  [[nodiscard]] bool empty() const noexcept { return position.empty(); }

  /// Checkpoint hooks (io/checkpoint.hpp's writer/reader, or anything with add/read): every array.
  template <class Writer>
  void save(Writer& w, const std::string& prefix) const {
    w.add(prefix + "position", position), w.add(prefix + "velocity", velocity),
        w.add(prefix + "omega", omega);
    w.add(prefix + "force", force), w.add(prefix + "torque", torque), w.add(prefix + "moment", moment);
    w.add(prefix + "radius", radius), w.add(prefix + "mass", mass), w.add(prefix + "inertia", inertia);
    w.add(prefix + "damping", damping), w.add(prefix + "angular_damping", angular_damping);
  }
  /// Reads every array into a new set and validate()s it (every array of one length, finite
  /// values) before it replaces this one: a refused load leaves the set unchanged.
  template <class Reader>
  void load(const Reader& r, const std::string& prefix) {
    particle_set s;
    r.read(prefix + "position", s.position), r.read(prefix + "velocity", s.velocity),
        r.read(prefix + "omega", s.omega);
    r.read(prefix + "force", s.force), r.read(prefix + "torque", s.torque),
        r.read(prefix + "moment", s.moment);
    r.read(prefix + "radius", s.radius), r.read(prefix + "mass", s.mass),
        r.read(prefix + "inertia", s.inertia);
    r.read(prefix + "damping", s.damping), r.read(prefix + "angular_damping", s.angular_damping);
    s.validate();
    *this = std::move(s);
  }

  /// Adds a solid sphere of the given radius and density at rest; returns its index.
  std::size_t add(const vector& x, Real r, Real density) {
    const std::size_t index = size();
    if (!(r > Real(0))) throw_invalid("radius[" + std::to_string(index) + "]", r, "must be positive");
    if (!(density > Real(0)))
      throw_invalid("density[" + std::to_string(index) + "]", density, "must be positive");
    if (!(std::isfinite(r) && std::isfinite(density)))
      throw_invalid(std::string(std::isfinite(r) ? "density[" : "radius[") + std::to_string(index) + "]",
                    std::isfinite(r) ? density : r, "must be positive and finite");
    if (!x.allFinite())
      throw_invalid("position[" + std::to_string(index) + "]", x.transpose(), "must be finite");
    const Real m = density * Real(4) / Real(3) * std::numbers::pi_v<Real> * r * r * r;
    position.push_back(x);
    velocity.push_back(vector::Zero());
    omega.push_back(zero_angular());
    force.push_back(vector::Zero());
    torque.push_back(zero_angular());
    moment.push_back(vector::Zero());
    radius.push_back(r);
    mass.push_back(m);
    inertia.push_back(Real(2) / Real(5) * m * r * r);
    damping.push_back(Real(0));
    angular_damping.push_back(Real(0));
    return index;
  }

  /// Adds a solid sphere of the given radius and mass with velocity v; returns its index.
  std::size_t add_with_mass(const vector& x, Real r, Real m, const vector& v = vector::Zero()) {
    const std::size_t index = size();
    if (!(r > Real(0) && std::isfinite(r))) {
      throw_invalid("radius[" + std::to_string(index) + "]", r, "must be positive and finite");
    }
    if (!(m > Real(0) && std::isfinite(m))) {
      throw_invalid("mass[" + std::to_string(index) + "]", m, "must be positive and finite");
    }
    if (!v.allFinite())
      throw_invalid("velocity[" + std::to_string(index) + "]", v.transpose(), "must be finite");
    const Real density = m / (Real(4) / Real(3) * std::numbers::pi_v<Real> * r * r * r);
    add(x, r, density);
    mass[index] = m;
    inertia[index] = Real(2) / Real(5) * m * r * r;
    velocity[index] = v;
    return index;
  }

  /// Checks that every array has size() entries and that every particle has a finite position,
  /// velocity and a positive finite radius, mass and inertia and non-negative damping. Throws
  /// invalid_parameter naming the first offending quantity with its particle index and value,
  /// e.g. "mrfluid: invalid radius[3] = -1: must be positive and finite".
  void validate() const {
    const std::size_t n = size();
    const auto check_size = [n](std::size_t m, const char* name) {
      require(m == n, std::string(name) + ".size()", m, "must equal position.size() = " + std::to_string(n));
    };
    check_size(velocity.size(), "velocity"), check_size(omega.size(), "omega"),
        check_size(force.size(), "force");
    check_size(torque.size(), "torque"), check_size(moment.size(), "moment"),
        check_size(radius.size(), "radius");
    check_size(mass.size(), "mass"), check_size(inertia.size(), "inertia"),
        check_size(damping.size(), "damping");
    check_size(angular_damping.size(), "angular_damping");
    for (std::size_t i = 0; i < n; ++i) {
      // the message is built only on failure (this runs over every particle at set-up)
      const auto check = [i](bool ok, const char* q, const auto& value, const char* requirement) {
        if (!ok) throw_invalid(std::string(q) + "[" + std::to_string(i) + "]", value, requirement);
      };
      check(radius[i] > Real(0) && std::isfinite(radius[i]), "radius", radius[i],
            "must be positive and finite");
      check(mass[i] > Real(0) && std::isfinite(mass[i]), "mass", mass[i], "must be positive and finite");
      check(inertia[i] > Real(0) && std::isfinite(inertia[i]), "inertia", inertia[i],
            "must be positive and finite");
      check(damping[i] >= Real(0) && std::isfinite(damping[i]), "damping", damping[i],
            "must be non-negative and finite");
      check(angular_damping[i] >= Real(0) && std::isfinite(angular_damping[i]), "angular_damping",
            angular_damping[i], "must be non-negative and finite");
      if (!position[i].allFinite()) check(false, "position", position[i].transpose(), "must be finite");
      if (!velocity[i].allFinite()) check(false, "velocity", velocity[i].transpose(), "must be finite");
      if constexpr (Dim == 2) {
        check(std::isfinite(omega[i]), "omega", omega[i], "must be finite");
      } else {
        if (!omega[i].allFinite()) check(false, "omega", omega[i].transpose(), "must be finite");
      }
      if (!moment[i].allFinite()) check(false, "moment", moment[i].transpose(), "must be finite");
    }
  }

  void reserve(std::size_t n) {
    position.reserve(n), velocity.reserve(n), omega.reserve(n), force.reserve(n), torque.reserve(n);
    moment.reserve(n), radius.reserve(n), mass.reserve(n), inertia.reserve(n);
    damping.reserve(n), angular_damping.reserve(n);
  }

  /// Zeroes forces and torques before the force evaluation of a step.
  void clear_forces() noexcept {
    for (auto& f : force) f.setZero();
    for (auto& t : torque) t = zero_angular();
  }

  /// Translational plus rotational kinetic energy, sum of m v^2 / 2 + I ω^2 / 2 [J].
  [[nodiscard]] Real kinetic_energy() const noexcept {
    Real e = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      Real w2;
      if constexpr (Dim == 2) {
        w2 = omega[i] * omega[i];
      } else {
        w2 = omega[i].squaredNorm();
      }
      e += mass[i] * velocity[i].squaredNorm() + inertia[i] * w2;
    }
    return Real(0.5) * e;
  }

  static angular_vector zero_angular() noexcept {
    if constexpr (Dim == 2) {
      return Real(0);
    } else {
      return angular_vector::Zero();
    }
  }
};

}  // namespace mrfluid
