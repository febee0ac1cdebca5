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

  [[nodiscard]] std::size_t size() const noexcept { return position.size(); }
  [[nodiscard]] bool empty() const noexcept { return position.empty(); }

  /// Adds a solid sphere of the given radius and density at rest; returns its index.
  std::size_t add(const vector& x, Real r, Real density) {
    const std::size_t index = size();
    require(r > Real(0), "radius[" + std::to_string(index) + "]", r, "must be positive");
    require(density > Real(0), "density[" + std::to_string(index) + "]", density, "must be positive");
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
    return index;
  }

  void reserve(std::size_t n) {
    position.reserve(n), velocity.reserve(n), omega.reserve(n), force.reserve(n), torque.reserve(n);
    moment.reserve(n), radius.reserve(n), mass.reserve(n), inertia.reserve(n);
  }

  /// Zeroes forces and torques before the force evaluation of a step.
  void clear_forces() noexcept {
    for (auto& f : force) f.setZero();
    for (auto& t : torque) t = zero_angular();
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
