// Observers for coupled_stepper::run: small value types with an `interval` (steps between calls)
// and operator()(const Stepper&), recording a time series. They run every N steps, outside the
// hot loop, and are template arguments of run(), so no indirect call enters a step. A user's own
// observer is any type with the same two members.
//
// Each writes its series as CSV (write_csv(path)): a header naming every column with its unit,
// then one row per call, every digit kept (17 significant digits), written atomically
// (io/atomic_file.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <string>
#include <vector>

#include "mrfluid/io/atomic_file.hpp"

namespace mrfluid {

namespace detail {
/// Writes `header` and rows(stream, k) for k < count to `path` (atomically), full precision.
template <class Row>
void write_observer_csv(const std::filesystem::path& path, const std::string& header, std::size_t count,
                        Row&& row) {
  atomic_ofstream f(path);
  f << std::setprecision(std::numeric_limits<double>::max_digits10) << header << '\n';
  for (std::size_t k = 0; k < count; ++k) {
    row(f, k);
    f << '\n';
  }
  f.commit();
}
}  // namespace detail

/// Total translational + rotational kinetic energy of the particles [J].
struct kinetic_energy_observer {
  std::size_t interval = 100;
  std::vector<double> time, energy;
  template <class Stepper>
  void operator()(const Stepper& s) {
    time.push_back(s.time());
    energy.push_back(static_cast<double>(s.particles().kinetic_energy()));
  }
  void write_csv(const std::filesystem::path& path) const {
    detail::write_observer_csv(path, "time_s,kinetic_energy_J", time.size(),
                               [&](std::ostream& f, std::size_t k) { f << time[k] << ',' << energy[k]; });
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
  void write_csv(const std::filesystem::path& path) const {
    detail::write_observer_csv(path, "time_s,contacts", time.size(),
                               [&](std::ostream& f, std::size_t k) { f << time[k] << ',' << contacts[k]; });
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

  /// Columns: time_s, then the fluid's force on the lower and upper lattice wall per component
  /// (lattice units, as recorded: convert with unit_converter::force_per_length_to_physical in 2D),
  /// then each DEM wall's contact force per component [N].
  void write_csv(const std::filesystem::path& path) const {
    const char* axis_name[] = {"x", "y", "z"};
    std::string header = "time_s";
    if (!fluid_lower.empty())
      for (const char* wall : {"fluid_lower", "fluid_upper"})
        for (int c = 0; c < Dim; ++c) header += std::string(",") + wall + "_" + axis_name[c] + "_lattice";
    const std::size_t walls = particle_walls.empty() ? 0 : particle_walls.front().size();
    for (std::size_t w = 0; w < walls; ++w)
      for (int c = 0; c < Dim; ++c) header += ",wall" + std::to_string(w) + "_contact_" + axis_name[c] + "_N";
    detail::write_observer_csv(path, header, time.size(), [&](std::ostream& f, std::size_t k) {
      f << time[k];
      if (!fluid_lower.empty())
        for (const auto* series : {&fluid_lower, &fluid_upper})
          for (double v : (*series)[k]) f << ',' << v;
      if (walls)
        for (const auto& w : particle_walls[k])
          for (double v : w) f << ',' << v;
    });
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
  void write_csv(const std::filesystem::path& path) const {
    detail::write_observer_csv(
        path, "time_s,iterations,relative_residual", time.size(),
        [&](std::ostream& f, std::size_t k) { f << time[k] << ',' << iterations[k] << ',' << residual[k]; });
  }
};

}  // namespace mrfluid
