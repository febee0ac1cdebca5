// The small scene the checkpoint fuzzer loads into and the seed generator writes: a 3 x 2 D2Q9
// fluid (two-lattice and AA streaming), a two-particle DEM system in a 10 x 10 box periodic
// along x (as tests/unit/io/test_checkpoint_corruption.cpp) and a mutual-dipole magnetic
// interaction over the same particles. Sections: "fluid.", "dem.", "magnetism." (the names
// coupled_stepper::save_checkpoint uses).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/magnetic/magnetic_interaction.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>

namespace fuzz {

using v2 = Eigen::Vector2d;
using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9>;
using fluid_aa_t = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, double, mrfluid::aa_pattern>;
using law_t = mrfluid::linear_spring_dashpot<>;
using sys_t = mrfluid::dem_system<2, law_t, mrfluid::velocity_verlet>;
using model_t = mrfluid::mutual_dipole<2>;
using magnetism_t = mrfluid::magnetic_interaction<model_t>;

inline const mrfluid::periodic_box<2>& box() {
  static const mrfluid::periodic_box<2> b(v2(0, 0), v2(10, 10), {true, false});
  return b;
}

template <class Fluid = fluid_t>
typename Fluid::params fluid_params() {
  typename Fluid::params p;
  p.extent = {3, 2};
  p.tau = 0.8;
  p.body_force = {1e-5, 0.0};
  return p;
}

inline sys_t make_system() {
  mrfluid::particle_set<2> p;
  p.add(v2(1, 1), 0.5, 1.0);
  p.add(v2(1.98, 1), 0.5, 1.0);
  return sys_t(p, box(), law_t({.stiffness = 10.0}));
}

inline magnetism_t make_magnetism(const sys_t& s) {
  model_t::params mp;
  mp.magnetic = mrfluid::magnetic_properties<2>::seed();
  mp.cutoff_radii = 4.0;  // r_c = 2 for R = 0.5; + skin 0.125 is below half the box
  return magnetism_t(model_t(mp), box(), s.particles(), magnetism_t::default_skin(s.max_radius()));
}

/// A checkpoint writer that keeps every section in memory: what an object's save() writes, to
/// compare an object before and after a refused load byte for byte (NaN equal to itself).
struct memory_writer {
  std::map<std::string, std::vector<char>> sections;
  template <class T>
  void add(const std::string& name, std::span<const T> values) {
    std::vector<char> bytes(values.size_bytes());
    if (!values.empty()) std::memcpy(bytes.data(), values.data(), values.size_bytes());
    sections[name] = std::move(bytes);
  }
  template <class T>
  void add(const std::string& name, const std::vector<T>& values) {
    add(name, std::span<const T>(values));
  }
  template <class T>
  void add_scalar(const std::string& name, T value) {
    add(name, std::span<const T>(&value, 1));
  }
  bool operator==(const memory_writer&) const = default;
};

template <class T>
memory_writer snapshot(const T& object) {
  memory_writer w;
  object.save(w, "x.");
  return w;
}

}  // namespace fuzz
