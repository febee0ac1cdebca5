// plan/dimensionless_groups.hpp against hand calculations and the seed's numbers.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "mrfluid/plan/dimensionless_groups.hpp"

using namespace mrfluid;

TEST_CASE("groups: the seed's magnetic time is 0.45 ms and Mn = gamma_dot t_m / 2") {
  // eta = 0.1 Pa s, mu_f = mu_0, mu_r = 2000, H0 = 1.33e4 A/m (Han, Feng & Owen 2010, Sec. 6):
  // beta = 1999/2002, mu_0 beta^2 H0^2 = 221.6 Pa, t_m = 0.1 / 221.6 = 4.512e-4 s (hand value, 4 digits).
  const double beta = clausius_mossotti(2000);
  CHECK(beta == doctest::Approx(1999.0 / 2002.0).epsilon(1e-15));
  const double mu0 = 4e-7 * std::numbers::pi;
  CHECK(magnetic_stress(mu0, beta, 1.33e4) == doctest::Approx(221.6).epsilon(2e-4));
  const double tm = magnetic_time(0.1, mu0, beta, 1.33e4);
  CHECK(tm == doctest::Approx(4.512e-4).epsilon(2e-4));
  CHECK(mason_number(0.1, 100.0, mu0, beta, 1.33e4) == doctest::Approx(0.5 * 100 * tm).epsilon(1e-14));
  CHECK_THROWS_AS((void)magnetic_time(0.1, mu0, beta, 0.0), invalid_parameter);
}

TEST_CASE("groups: Reynolds, Mach, response time and the touching force by hand") {
  CHECK(reynolds_number(1000, 1e-3, 1.5e-6, 0.1) == doctest::Approx(1.5e-5).epsilon(1e-14));
  // c_s = h / (sqrt(3) dt): U = c_s gives Ma = 1
  CHECK(lattice_mach_number(0.5e-6 / (std::sqrt(3.0) * 1e-9), 0.5e-6, 1e-9) ==
        doctest::Approx(1.0).epsilon(1e-14));
  // 2 rho_p R^2 / (9 eta) for iron: 3.5e-8 s, the m / (6 pi eta R) of the seed's particles
  const double R = 1.5e-6, rho = 7000;
  CHECK(particle_response_time(rho, R, 0.1) ==
        doctest::Approx(rho * 4.0 / 3.0 * std::numbers::pi * R * R * R / (6 * std::numbers::pi * 0.1 * R))
            .epsilon(1e-14));
  // F = 6 mu_f m0^2 / (4 pi (2R)^4), m0 = 4 pi beta R^3 H0: 2.36e-9 N for the seed (hand value)
  const double f = touching_force_fixed(4e-7 * std::numbers::pi, R, clausius_mossotti(2000), 1.33e4);
  CHECK(f == doctest::Approx(2.36e-9).epsilon(3e-3));
  CHECK(mutual_pair_factor(1.0, 2.0) == doctest::Approx(16.0 / 9.0).epsilon(1e-14));  // beta -> 1 touching
}

TEST_CASE("groups: the mutual approach time integrates dr/dt = -2F/gamma (and tends to the fixed one)") {
  // Independent check: integrate dt = -gamma r^4 (1 - 2 beta/u^3)^2 dr / (2A) numerically
  // (Simpson, 2000 panels: error ~1e-12 of the integral), in units of t_m = 8 gamma R^5 / (2A) / 8.
  const double beta = 0.9, u0 = 4, u1 = 2.02;
  const int n = 2000;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double u = u1 + (u0 - u1) * k / n, s = 1 - 2 * beta / (u * u * u);
    const double g = u * u * u * u * s * s;
    sum += g * (k == 0 || k == n ? 1 : (k % 2 ? 4 : 2));
  }
  const double integral = sum * (u0 - u1) / (3.0 * n);
  CHECK(pair_approach_time_mutual(1.0, beta, u0, u1) == doctest::Approx(integral / 8.0).epsilon(1e-10));
  CHECK(pair_approach_time_mutual(1.0, 0.0, u0, u1) ==
        doctest::Approx(pair_approach_time_fixed(1.0, u0, u1)).epsilon(1e-14));
}
