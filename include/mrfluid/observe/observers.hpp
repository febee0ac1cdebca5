// Observers for coupled_stepper::run: small value types with an `interval` (steps between calls)
// and operator()(const Stepper&), recording a time series. They run every N steps, outside the
// hot loop, and are template arguments of run(), so no indirect call enters a step. A user's own
// observer is any type with the same two members.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace mrfluid {

/// Total translational + rotational kinetic energy of the particles [J].
struct kinetic_energy_observer {
  std::size_t interval = 100;
  std::vector<double> time, energy;
  template <class Stepper>
  void operator()(const Stepper& s) {
    time.push_back(s.time());
    energy.push_back(static_cast<double>(s.particles().kinetic_energy()));
  }
};

/// Number of particle-particle and particle-wall contacts of the last force evaluation.
struct contact_count_observer {
  std::size_t interval = 100;
  std::vector<double> time;
  std::vector<std::size_t> contacts;
  template <class Stepper>
  void operator()(const Stepper& s) {
    time.push_back(s.time());
    contacts.push_back(s.dem().contacts());
  }
};

/// Force on each wall: the fluid's momentum-exchange force on the lattice walls along `axis`
/// (lattice units; per unit depth in 2D) and the particles' contact force on the DEM walls [N].
template <int Dim>
struct wall_force_observer {
  std::size_t interval = 100;
  std::size_t axis = 1;  ///< lattice walls normal to this axis
  std::vector<double> time;
  std::vector<std::array<double, Dim>> fluid_lower, fluid_upper;
  std::vector<std::vector<std::array<double, Dim>>> particle_walls;
  template <class Stepper>
  void operator()(const Stepper& s) {
    time.push_back(s.time());
    if constexpr (Stepper::has_fluid) {
      fluid_lower.push_back(to_array(s.fluid().wall_force(axis, 0)));
      fluid_upper.push_back(to_array(s.fluid().wall_force(axis, 1)));
    }
    if constexpr (Stepper::has_particles) {
      std::vector<std::array<double, Dim>> w;
      for (const auto& wall : s.dem().walls()) w.push_back(to_array(wall.force));
      particle_walls.push_back(std::move(w));
    }
  }

 private:
  template <class V>
  static std::array<double, Dim> to_array(const V& v) {
    std::array<double, Dim> a{};
    for (int k = 0; k < Dim; ++k) a[static_cast<std::size_t>(k)] = static_cast<double>(v[k]);
    return a;
  }
};

/// Iterations and final residual of the magnetic moment solver at the last update.
struct solver_iterations_observer {
  std::size_t interval = 100;
  std::vector<double> time;
  std::vector<int> iterations;
  std::vector<double> residual;
  template <class Stepper>
  void operator()(const Stepper& s) {
    time.push_back(s.time());
    iterations.push_back(s.last_magnetic_report().iterations);
    residual.push_back(s.last_magnetic_report().residual);
  }
};

}  // namespace mrfluid
