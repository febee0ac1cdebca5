// VTK snapshots of a planned run, in SI units, as ParaView series: particles_NNNN.vtp listed with
// their times in particles.pvd and, for a resolved run, the fluid velocity [m/s] in fluid_NNNN.vti
// listed in fluid.pvd. Each .pvd is rewritten after every snapshot, so a run stopped early leaves
// a complete series of what it wrote.
//
//   planned_snapshots snapshots(plan, out);
//   snapshots.write(stepper);   // particles with their chain labels, and the fluid when resolved
//   snapshots.write(stepper.time(), stepper.particles());                    // particles only
//   snapshots.write(stepper.time(), stepper.particles(), stepper.fluid());   // and the fluid
//
// Particle files hold radius, velocity [m/s], force [N], moment [A m^2], omega, torque, mass (the
// plan's, mass-scaled) and, from write(stepper), `chain`: the chain label of each particle (-1:
// isolated), contacts within 5 % of R_i + R_j, chain axes measured against the plan's field.
#pragma once

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/io/vtk.hpp"
#include "mrfluid/observe/chains.hpp"
#include "mrfluid/plan/scene_planner.hpp"

namespace mrfluid {

class planned_snapshots {
 public:
  planned_snapshots(const scene_plan& plan, std::filesystem::path out)
      : velocity_scale_(plan.resolved() ? plan.velocity_scale() : 0.0),
        spacing_(plan.scene.lattice_spacing),
        field_(plan.scene.field),
        out_(std::move(out)) {}

  /// A coupled stepper's particles with their chain labels and, for a resolved run, its fluid.
  template <class Stepper>
  requires requires(const Stepper& s) { s.dem().box(); }
  void write(const Stepper& s) {
    const auto& p = s.particles();
    using real = std::remove_cvref_t<decltype(p.radius[0])>;
    constexpr int dim = std::remove_cvref_t<decltype(p.position[0])>::RowsAtCompileTime;
    real r_max = 0;
    for (const auto r : p.radius) r_max = std::max(r_max, r);
    const real tolerance = real(0.05);
    cell_list<dim, real> cells(s.dem().box(), r_max > 0 ? 2 * r_max * (1 + tolerance) : real(1));
    const auto pairs = cells.find_pairs(p.position);
    Eigen::Matrix<real, dim, 1> field = Eigen::Matrix<real, dim, 1>::Zero();
    field[dim - 1] = real(field_);  // the plan's field is along the last axis
    const auto labels =
        find_chains(p, s.dem().box(), std::span<const index_pair>(pairs), field, tolerance).label;
    if constexpr (Stepper::resolved)
      write(s.time(), p, s.fluid(), labels);
    else
      write(s.time(), p, labels);
  }

  template <class Particles>
  void write(double time, const Particles& particles, std::span<const int> chain = {}) {
    const std::string name = numbered("particles", "vtp");
    write_vtk_particles(out_ / name, particles, vtk_encoding::binary, chain);
    particle_series_.emplace_back(time, name);
    write_vtk_series(out_ / "particles.pvd", particle_series_);
    ++count_;
  }

  /// The particles and the fluid velocity of the lattice (converted from lattice units to m/s).
  template <class Particles, class Fluid>
  requires requires(const Fluid& f) { f.macroscopic(); }
  void write(double time, const Particles& particles, const Fluid& fluid, std::span<const int> chain = {}) {
    require(velocity_scale_ > 0, "plan.hydrodynamics", "free draining", "has no fluid to write");
    const auto m = fluid.macroscopic();
    constexpr std::size_t dim = std::tuple_size_v<std::remove_cvref_t<decltype(m.u)>>;
    std::array<std::vector<double>, dim> u;
    for (std::size_t a = 0; a < dim; ++a) {
      u[a].resize(m.u[a].size());
      for (std::size_t k = 0; k < u[a].size(); ++k) u[a][k] = velocity_scale_ * m.u[a][k];
    }
    const auto& e = fluid.extent();
    vtk_image image = vtk_image::lattice({e[0], e[1], dim == 3 ? e[dim - 1] : 1}, spacing_);
    if constexpr (dim == 3)
      image.add_vector("velocity_m_per_s", u[0], u[1], u[2]);
    else
      image.add_vector("velocity_m_per_s", u[0], u[1]);
    const std::string name = numbered("fluid", "vti");
    image.write((out_ / name).string());
    fluid_series_.emplace_back(time, name);
    write_vtk_series(out_ / "fluid.pvd", fluid_series_);
    write(time, particles, chain);
  }

  /// Snapshots written so far.
  [[nodiscard]] int count() const noexcept { return count_; }

 private:
  [[nodiscard]] std::string numbered(const char* stem, const char* extension) const {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%04d.%s", stem, count_, extension);
    return name;
  }

  double velocity_scale_, spacing_, field_;
  std::filesystem::path out_;
  std::vector<std::pair<double, std::string>> particle_series_, fluid_series_;
  int count_ = 0;
};

}  // namespace mrfluid
