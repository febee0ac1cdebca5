// mrfluid::hydrodynamic_loads: the per-particle force and torque the fluid exerted in one step, in
// lattice units (coupling/hydrodynamic_force.hpp sums them from the coverage map and converts them
// to SI). A header of its own so that what only holds loads (mpi/distributed_dem.hpp carries them
// with migrating particles) need not include the coverage map.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace mrfluid {

/// Per-particle hydrodynamic force and torque in lattice units (2D: per unit depth; torque the
/// z-component).
template <int Dim, class Real = double>
struct hydrodynamic_loads {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using angular = std::conditional_t<Dim == 2, Real, Eigen::Matrix<Real, 3, 1>>;
  std::vector<vector> force;
  std::vector<angular> torque;

  /// A particle's force and torque together (the sums of sum_hydrodynamic_loads).
  struct load {
    vector force = vector::Zero();
    angular torque = angular_zero();
    load& operator+=(const load& o) {
      force += o.force, torque += o.torque;
      return *this;
    }
  };
  std::vector<load> total, partial;  ///< sum_hydrodynamic_loads' work space

  static angular angular_zero() {
    if constexpr (Dim == 2) {
      return Real(0);
    } else {
      return angular::Zero();
    }
  }

  void resize(std::size_t n) {
    force.assign(n, vector::Zero());
    if constexpr (Dim == 2) {
      torque.assign(n, Real(0));
    } else {
      torque.assign(n, angular::Zero());
    }
  }
  /// Total force on all particles.
  [[nodiscard]] vector total_force() const {
    vector s = vector::Zero();
    for (const auto& f : force) s += f;
    return s;
  }
};

}  // namespace mrfluid
