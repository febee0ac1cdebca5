#include <doctest/doctest.h>

#include <cmath>
#include <mrfluid/core/units.hpp>
#include <string>

namespace {
// The seed's shear study (Sec. 4.2): h = 0.5 um, tau = 0.75, nu = 1e-4 m^2/s (eta = 0.1 Pa s, rho = 1000).
mrfluid::unit_converter seed() { return {0.5e-6, 0.75, 1e-4, 1000.0}; }

void check_rejects(double h, double tau, double nu, double rho, const std::string& name,
                   const std::string& value) {
  try {
    const mrfluid::unit_converter u(h, tau, nu, rho);
    FAIL("unit_converter accepted " << name << " = " << value);
  } catch (const mrfluid::invalid_parameter& e) {
    const std::string what = e.what();
    CHECK(e.parameter() == name);
    CHECK(what.find(name) != std::string::npos);
    CHECK(what.find(value) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("seed numbers: dt = 2.0833e-10 s, c = 2400 m/s (seed Sec. 6.2: Han, Feng & Owen 2010)") {
  const auto u = seed();
  CHECK(u.time_step() == doctest::Approx(2.0833333e-10).epsilon(1e-6));
  CHECK(u.lattice_speed() == doctest::Approx(2400.0).epsilon(1e-12));
  CHECK(u.speed_of_sound() == doctest::Approx(2400.0 / std::sqrt(3.0)).epsilon(1e-12));
  CHECK(u.dynamic_viscosity() == doctest::Approx(0.1));
  CHECK(u.lattice_viscosity() == doctest::Approx(1.0 / 12.0));
  // Eq. 3.10 in both of its forms: nu = (tau - 1/2) h^2 / (3 dt) = (tau - 1/2) c h / 3.
  const double h = u.lattice_spacing();
  CHECK((u.tau() - 0.5) * h * h / (3.0 * u.time_step()) == doctest::Approx(1e-4).epsilon(1e-12));
  CHECK((u.tau() - 0.5) * u.lattice_speed() * h / 3.0 == doctest::Approx(1e-4).epsilon(1e-12));
  CHECK(u.kinematic_viscosity_to_lattice(1e-4) == doctest::Approx(1.0 / 12.0).epsilon(1e-12));
  // The seed's domain 0.237 mm x 0.1 mm is 474 x 200 spacings (475 x 201 nodes).
  CHECK(u.length_to_lattice(0.237e-3) == doctest::Approx(474.0).epsilon(1e-12));
  CHECK(u.length_to_lattice(0.1e-3) == doctest::Approx(200.0).epsilon(1e-12));
}

TEST_CASE("from_time_step inverts the tau form") {
  const auto u = seed();
  const auto v = mrfluid::unit_converter::from_time_step(0.5e-6, u.time_step(), 1e-4, 1000.0);
  CHECK(v.tau() == doctest::Approx(0.75).epsilon(1e-12));
  CHECK(v.time_step() == doctest::Approx(u.time_step()).epsilon(1e-12));
}

TEST_CASE("units of each quantity") {
  const mrfluid::unit_converter u(2.0, 1.0, 3.0, 5.0);  // dt = 0.5 * 4 / 9 = 2/9
  const double dt = 2.0 / 9.0;
  CHECK(u.time_step() == doctest::Approx(dt).epsilon(1e-14));
  CHECK(u.velocity_to_physical(1.0) == doctest::Approx(2.0 / dt));
  CHECK(u.acceleration_to_physical(1.0) == doctest::Approx(2.0 / (dt * dt)));
  CHECK(u.mass_to_physical(1.0) == doctest::Approx(5.0 * 8.0));
  CHECK(u.force_to_physical(1.0) == doctest::Approx(5.0 * 16.0 / (dt * dt)));
  CHECK(u.force_per_length_to_physical(1.0) == doctest::Approx(5.0 * 8.0 / (dt * dt)));
  CHECK(u.force_per_area_to_physical(1.0) == doctest::Approx(5.0 * 4.0 / (dt * dt)));
  CHECK(u.stress_to_physical(1.0) == doctest::Approx(5.0 * 4.0 / (dt * dt)));
  CHECK(u.force_per_volume_to_physical(1.0) == doctest::Approx(5.0 * 2.0 / (dt * dt)));
  CHECK(u.dynamic_viscosity_to_physical(u.lattice_viscosity()) == doctest::Approx(15.0));
  CHECK(u.kinematic_viscosity_to_physical(u.lattice_viscosity()) == doctest::Approx(3.0));
  CHECK(u.torque_to_physical(1.0) == doctest::Approx(5.0 * 32.0 / (dt * dt)));
  CHECK(u.rate_to_physical(1.0) == doctest::Approx(1.0 / dt));
  // Consistency: stress x area = force; force per length x length = force; stress = eta x rate.
  CHECK(u.stress_to_physical(0.3) * 4.0 == doctest::Approx(u.force_to_physical(0.3)));
  CHECK(u.force_per_length_to_physical(0.3) * 2.0 == doctest::Approx(u.force_to_physical(0.3)));
  CHECK(u.stress_to_physical(u.lattice_viscosity() * 0.01) ==
        doctest::Approx(u.dynamic_viscosity() * u.rate_to_physical(0.01)));
}

TEST_CASE("round trips are the identity") {
  const auto u = seed();
  const double x = 0.37;
  CHECK(u.length_to_physical(u.length_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.time_to_physical(u.time_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.velocity_to_physical(u.velocity_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.rate_to_physical(u.rate_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.acceleration_to_physical(u.acceleration_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.density_to_physical(u.density_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.mass_to_physical(u.mass_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.force_to_physical(u.force_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.force_per_length_to_physical(u.force_per_length_to_lattice(x)) ==
        doctest::Approx(x).epsilon(1e-14));
  CHECK(u.force_per_area_to_physical(u.force_per_area_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.stress_to_physical(u.stress_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.force_per_volume_to_physical(u.force_per_volume_to_lattice(x)) ==
        doctest::Approx(x).epsilon(1e-14));
  CHECK(u.kinematic_viscosity_to_physical(u.kinematic_viscosity_to_lattice(x)) ==
        doctest::Approx(x).epsilon(1e-14));
  CHECK(u.dynamic_viscosity_to_physical(u.dynamic_viscosity_to_lattice(x)) ==
        doctest::Approx(x).epsilon(1e-14));
  CHECK(u.torque_to_physical(u.torque_to_lattice(x)) == doctest::Approx(x).epsilon(1e-14));
  CHECK(u.density_to_lattice(1000.0) == doctest::Approx(1.0));
}

TEST_CASE("Mach and Reynolds numbers") {
  const auto u = seed();
  const double cs = 2400.0 / std::sqrt(3.0);
  CHECK(u.mach_number(cs) == doctest::Approx(1.0));
  CHECK(u.mach_number(-0.1 * cs) == doctest::Approx(0.1));
  CHECK(u.mach_number_lattice(u.velocity_to_lattice(12.0)) == doctest::Approx(u.mach_number(12.0)));
  CHECK(u.reynolds_number(0.01, 0.1e-3) == doctest::Approx(0.01 * 0.1e-3 / 1e-4));
  CHECK(u.reynolds_number_lattice(u.velocity_to_lattice(0.01), u.length_to_lattice(0.1e-3)) ==
        doctest::Approx(u.reynolds_number(0.01, 0.1e-3)));
}

TEST_CASE("invalid inputs are rejected, naming the parameter and value") {
  check_rejects(0.5e-6, 0.5, 1e-4, 1000.0, "relaxation_time", "0.5");
  check_rejects(0.5e-6, 0.3, 1e-4, 1000.0, "relaxation_time", "0.3");
  check_rejects(0.0, 0.75, 1e-4, 1000.0, "lattice_spacing", "0");
  check_rejects(-1.0, 0.75, 1e-4, 1000.0, "lattice_spacing", "-1");
  check_rejects(0.5e-6, 0.75, -2e-4, 1000.0, "kinematic_viscosity", "-0.0002");
  check_rejects(0.5e-6, 0.75, 1e-4, 0.0, "density", "0");
  check_rejects(0.5e-6, 0.75, 1e-4, NAN, "density", "nan");
  CHECK_THROWS_AS((void)mrfluid::unit_converter::from_time_step(0.5e-6, -1.0, 1e-4, 1000.0),
                  mrfluid::invalid_parameter);
}
