#include <doctest/doctest.h>

#include <limits>
#include <mrfluid/coupling/coupling_units.hpp>
#include <mrfluid/coupling/subcycling.hpp>
#include <mrfluid/dem/contact/critical_time_step.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/walls.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <random>

TEST_CASE("subcycle_count: the seed's shear case needs 2 sub-steps (Eq. 4.1 as printed says 3, the text 1)") {
  // Seed Section 6.2: h = 0.5 um, tau = 0.75, eta = 0.1 Pa s, rho = 1000 kg/m^3 -> dt = 2.08e-10 s;
  // the DEM step with a safety factor of 0.1 is 1.67e-10 s.
  const mrfluid::unit_converter u(0.5e-6, 0.75, 1e-4, 1000.0);
  CHECK(u.time_step() == doctest::Approx(2.0833333e-10).epsilon(1e-6));
  const double dt_dem = 1.67e-10;
  CHECK(mrfluid::subcycle_count(u.time_step(), dt_dem) == 2);
  CHECK(mrfluid::subcycle_time_step(u.time_step(), dt_dem) <= dt_dem);
  CHECK(mrfluid::seed_eq_4_1_as_printed(u.time_step(), dt_dem) == 3);
  CHECK(mrfluid::subcycle_count(2.08e-10, 1.67e-10) == 2);  // the rounded values printed in the seed
}

// docs/theory.md and docs/coupling.md: the seed's DEM step (1.67e-10 s at its safety factor 0.1)
// gives 2 sub-steps; dem_system::recommended_time_step() gives 2.458e-10 s, hence 1 sub-step, for
// the shear scene of bench/coupled.cpp (iron's E = 200 GPa, nu = 0.29, which the seed does not
// state; Hertz tangent stiffness at the characteristic overlap 1 % of R; the stiffest contact is
// particle - rigid wall: R* = R, m* = m). The same bound and safety factor give the seed's
// 1.67e-10 s at an overlap of 4.69 % of R (the step goes as overlap^(-1/4)). Tolerances: half a
// unit in the last printed digit (2e-4 of 2.458, 3e-3 of 1.67).
TEST_CASE(
    "docs/theory: the library's DEM step for the seed's shear scene (2.458e-10 s) and the seed's (1.67e-10 "
    "s)") {
  using namespace mrfluid;
  using V2 = Eigen::Vector2d;
  const double h = 0.5e-6, R = 1.5e-6, L = 475 * h, H = 201 * h;
  const hertz<double> pair_law({200e9, 0.29});
  const hertz<double> wall_law({200e9, 0.29}, {std::numeric_limits<double>::infinity(), 0.29});
  particle_set<2> p;
  p.add(V2(L / 2, H / 2), R, 7000.0);
  const periodic_box<2> box(V2(0, 0), V2(L, H), {true, false});
  std::vector<flat_wall<2>> walls{flat_wall<2>::make(V2(0, 0), V2(0, 1)),
                                  flat_wall<2>::make(V2(0, H), V2(0, -1))};
  const dem_system<2, hertz<double>, central_difference> dem(p, box, pair_law, wall_law, walls);
  CHECK(default_safety_factor == 0.1);  // the seed's factor (Sec. 2.2)
  const double dt_lib = dem.recommended_time_step();
  CHECK(dt_lib == doctest::Approx(2.458e-10).epsilon(2e-4));
  // the wall contact is the stiffest: the pair bound alone is longer (2.923e-10 s)
  const double m = p.mass[0];
  CHECK(0.1 * critical_time_step(pair_law, R / 2, m / 2, 0.01 * R) ==
        doctest::Approx(2.923e-10).epsilon(2e-4));
  CHECK(0.1 * critical_time_step(wall_law, R, m, 0.01 * R) == doctest::Approx(dt_lib).epsilon(1e-12));
  const unit_converter u(h, 0.75, 1e-4, 1000.0);
  CHECK(subcycle_count(u.time_step(), dt_lib) == 1);
  // the seed's 1.67e-10 s: the same bound with 2.17 times the stiffness per unit mass,
  // i.e. the particle-wall contact at 4.69 % of R
  const double dt_seed = 0.1 * critical_time_step(wall_law, R, m, 0.0469 * R);
  CHECK(dt_seed == doctest::Approx(1.67e-10).epsilon(3e-3));
  CHECK((dt_lib / 1.67e-10) * (dt_lib / 1.67e-10) == doctest::Approx(2.17).epsilon(3e-3));
  CHECK(subcycle_count(u.time_step(), dt_seed) == 2);
}

TEST_CASE("subcycle_count: the smallest n with dt/n <= dt_D, exact at integer ratios") {
  CHECK(mrfluid::subcycle_count(1.0, 1.0) == 1);
  CHECK(mrfluid::subcycle_count(1.0, 5.0) == 1);  // a DEM step above the fluid step: no subcycling
  CHECK(mrfluid::subcycle_count(3e-10, 1e-10) == 3);
  CHECK(mrfluid::subcycle_count(0.3, 0.1) == 3);  // 0.3/0.1 = 2.9999999999999996 in double
  CHECK(mrfluid::subcycle_count(0.7, 0.1) == 7);  // 0.7/0.1 = 6.999999999999999
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  bool smallest = true;
  for (int t = 0; t < 10000; ++t) {
    const double dt = std::pow(10.0, u(gen)), dtd = std::pow(10.0, u(gen) - 1.0);
    const int n = mrfluid::subcycle_count(dt, dtd);
    smallest = smallest && n >= 1 && dt / n <= dtd && (n == 1 || dt / (n - 1) > dtd);
    // Eq. 4.1 as printed always exceeds the smallest count by at least one.
    smallest = smallest && mrfluid::seed_eq_4_1_as_printed(dt, dtd) >= n + 1;
  }
  CHECK(smallest);
}

TEST_CASE("subcycle_count: rejects non-positive, non-finite and absurd inputs naming them") {
  CHECK_THROWS_WITH_AS((void)mrfluid::subcycle_count(0.0, 1.0), doctest::Contains("fluid_dt"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::subcycle_count(1.0, -1.0), doctest::Contains("dem_dt"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_AS((void)mrfluid::subcycle_count(1.0, std::nan("")), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::subcycle_count(1.0, 1e-12), doctest::Contains("units"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("coupling_units: the quasi-3D factor 2R of Eq. 3.13 and the force units") {
  const mrfluid::unit_converter u(0.5e-6, 0.75, 1e-4, 1000.0);
  const mrfluid::coupling_units<2> cu2(u);
  const mrfluid::coupling_units<3> cu3(u);
  const double radius = 1.5e-6;  // the seed's particle, R = 3 h
  const double sum = 2.5e-4;     // a lattice force sum (per unit depth in 2D)
  // 2D: force per unit depth [N/m] times the sphere's depth 2R.
  CHECK(cu2.hydrodynamic_force_to_physical(sum, radius) ==
        doctest::Approx(u.force_per_length_to_physical(sum) * 2 * radius).epsilon(1e-14));
  CHECK(cu2.hydrodynamic_force_to_particle(sum, 3.0) == doctest::Approx(6 * sum).epsilon(1e-15));
  // 3D: the lattice sum is already the force.
  CHECK(cu3.hydrodynamic_force_to_physical(sum, radius) ==
        doctest::Approx(u.force_to_physical(sum)).epsilon(1e-15));
  // The force unit is rho c^2 h^2 = rho h^4 / dt^2.
  const double c = u.lattice_speed(), h = u.lattice_spacing();
  CHECK(cu3.force_to_physical(1.0) == doctest::Approx(1000.0 * c * c * h * h).epsilon(1e-14));
  // Torque in 2D: torque per unit depth [N] times 2R.
  CHECK(cu2.hydrodynamic_torque_to_physical(sum, radius) ==
        doctest::Approx(sum * 1000.0 * c * c * h * h * 2 * radius).epsilon(1e-14));
  CHECK_THROWS_AS((void)cu2.hydrodynamic_force_to_particle(sum, 0.0), mrfluid::invalid_parameter);
}

TEST_CASE("coupling_units: Eq. 4.2 in lattice units gives the same motion as Eq. 2.1 in SI") {
  const mrfluid::unit_converter u(0.5e-6, 0.75, 1e-4, 1000.0);
  const mrfluid::coupling_units<2> cu(u);
  // A seed particle: R = 1.5 um, rho_p = 7000 kg/m^3, moving at 1 mm/s with 1e3 rad/s.
  const double r = 1.5e-6, m = 7000.0 * 4.0 / 3.0 * 3.141592653589793 * r * r * r, inertia = 0.4 * m * r * r;
  const double cd = 3e-9, cr = 2e-20, v = 1e-3, w = 1e3, f = 4e-9, t = 3e-15;
  const double a_si = (f - cd * v) / m, alpha_si = (t - cr * w) / inertia;
  // Rotational damping C_r [kg m^2/s] scales as inertia / time.
  const double cr_bar = cu.inertia_to_lattice(cr) * u.time_step();
  const double a_bar = (cu.force_to_lattice(f) - cu.damping_to_lattice(cd) * cu.velocity_to_lattice(v)) /
                       cu.mass_to_lattice(m);
  const double alpha_bar =
      (cu.torque_to_lattice(t) - cr_bar * cu.angular_velocity_to_lattice(w)) / cu.inertia_to_lattice(inertia);
  CHECK(u.acceleration_to_physical(a_bar) == doctest::Approx(a_si).epsilon(1e-12));
  CHECK(alpha_bar / (u.time_step() * u.time_step()) == doctest::Approx(alpha_si).epsilon(1e-12));
  // Round trips.
  CHECK(cu.mass_to_physical(cu.mass_to_lattice(m)) == doctest::Approx(m).epsilon(1e-15));
  CHECK(cu.inertia_to_physical(cu.inertia_to_lattice(inertia)) == doctest::Approx(inertia).epsilon(1e-15));
  CHECK(cu.damping_to_physical(cu.damping_to_lattice(cd)) == doctest::Approx(cd).epsilon(1e-15));
  // The seed particle is R = 3 lattice units and M_bar = 7 (4/3) pi 3^3.
  CHECK(cu.length_to_lattice(r) == doctest::Approx(3.0).epsilon(1e-14));
  CHECK(cu.mass_to_lattice(m) == doctest::Approx(7.0 * 4.0 / 3.0 * 3.141592653589793 * 27.0).epsilon(1e-13));
}
