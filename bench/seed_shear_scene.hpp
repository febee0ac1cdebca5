// The seed's shear scene (Han, Feng & Owen 2010, Section 6.2) as the coupled benchmarks build it
// (bench/coupled.cpp, bench/mpi/coupled.cpp): a 475 x 201 D2Q9 lattice (h = 0.5 um) between a
// fixed bottom and a moving top wall, 341 particles (10 % area fraction, R = 3 h, placed at random
// with a fixed seed), Hertz contact with iron's E and nu, the seed's field and permeabilities.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <mrfluid/core/box.hpp>
#include <mrfluid/core/particles.hpp>
#include <mrfluid/core/units.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/walls.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/magnetic/magnetic_properties.hpp>
#include <numbers>
#include <random>
#include <vector>

namespace mrfluid::bench::seed_shear {

using V2 = Eigen::Vector2d;

constexpr double h = 0.5e-6, tau = 0.75, nu = 1e-4, rho_f = 1000.0;
constexpr double R = 1.5e-6, rho_p = 7000.0, E_iron = 200e9, nu_iron = 0.29;
constexpr std::size_t nx = 475, ny = 201, n_particles = 341;
constexpr double u_wall_lattice = 0.01;  // lattice Mach 0.017

inline const unit_converter& units() {
  static const unit_converter u(h, tau, nu, rho_f);
  return u;
}

/// The lattice: periodic along x, walls across y, the top one moving along x at u_wall_lattice.
inline fluid_params<2, double> fluid() {
  fluid_params<2, double> p;
  p.extent = {nx, ny};
  p.tau = tau;
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {u_wall_lattice, 0.0};
  return p;
}

inline periodic_box<2> box() { return {V2(0, 0), V2(double(nx) * h, double(ny) * h), {true, false}}; }

/// n_particles spheres at random positions (seed 2010), none closer than 2.1 R, none within
/// 1.05 R of a wall.
inline particle_set<2> particles() {
  const periodic_box<2> b = box();
  std::mt19937 rng(2010);
  std::uniform_real_distribution<double> ux(0.0, b.length()[0]), uy(R * 1.05, b.length()[1] - R * 1.05);
  particle_set<2> p;
  p.reserve(n_particles);
  while (p.size() < n_particles) {
    const V2 x(ux(rng), uy(rng));
    bool ok = true;
    for (std::size_t k = 0; k < p.size() && ok; ++k) ok = b.minimum_image(p.position[k], x).norm() > 2.1 * R;
    if (ok) p.add(x, R, rho_p);
  }
  return p;
}

inline std::vector<flat_wall<2>> walls() {
  const double u_wall = u_wall_lattice * units().lattice_speed();
  return {flat_wall<2>::make(V2(0, 0), V2(0, 1)),
          flat_wall<2>::make(V2(0, box().length()[1]), V2(0, -1), V2(u_wall, 0))};
}

inline hertz<double> pair_law() { return hertz<double>({E_iron, nu_iron}); }
/// Rigid walls: the contact's stiffness is the sphere's alone.
inline hertz<double> wall_law() {
  return hertz<double>({E_iron, nu_iron}, {std::numeric_limits<double>::infinity(), nu_iron});
}

inline magnetic_properties<2> magnetism() {
  magnetic_properties<2> mp;
  mp.mu_f = 4e-7 * std::numbers::pi;
  mp.mu_p = 2000 * mp.mu_f;
  mp.H0 = V2(0, 1.33e4);
  return mp;
}

}  // namespace mrfluid::bench::seed_shear
