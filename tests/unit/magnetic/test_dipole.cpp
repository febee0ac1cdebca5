// Point-dipole evaluators (dipole.hpp) and magnetic properties (magnetic_properties.hpp).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "mrfluid/magnetic/dipole.hpp"
#include "mrfluid/magnetic/magnetic_properties.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;
constexpr double mu0 = 4e-7 * pi;

TEST_CASE("magnetic_properties: chi, chi_e, C_p (Eq. 2.15)") {
  magnetic_properties<3> mp;
  mp.mu_f = mu0;
  mp.mu_p = 2000 * mu0;
  mp.H0 = V3(0, 0, 1.33e4);
  CHECK(mp.permeability_ratio() == doctest::Approx(2000).epsilon(1e-14));
  CHECK(mp.chi_e() == doctest::Approx(3.0 * 1999 / 2002).epsilon(1e-14));
  const double R = 1.5e-6;
  CHECK(mp.C_p(R) == doctest::Approx(4 * pi * R * R * R / 3 * mp.chi_e()).epsilon(1e-14));
  CHECK(mp.primary_moment(R).z() == doctest::Approx(mp.C_p(R) * 1.33e4).epsilon(1e-14));
  mp.mu_f = -1;
  CHECK_THROWS_AS(mp.validate(), invalid_parameter);
}

// F = -grad U by central differences, for arbitrary (non-parallel) moments and all angles.
// Step h = 1e-5 r: truncation O(h^2) ~ 1e-10 relative, round-off ~ eps / 1e-5 ~ 1e-11; the
// tolerance 1e-7 of the force scale 3 mu m1 m2 / (4 pi r^4) leaves a wide margin.
template <class V>
void check_gradient(const V& m1, const V& m2, const V& r) {
  const double mu = mu0;
  const V f = dipole::force(mu, m1, m2, r);
  const double h = 1e-5 * r.norm();
  V g;
  for (int a = 0; a < r.size(); ++a) {
    V rp = r, rm = r;
    rp[a] += h, rm[a] -= h;
    g[a] = -(dipole::energy(mu, m1, m2, rp) - dipole::energy(mu, m1, m2, rm)) / (2 * h);
  }
  const double scale = 3 * mu * m1.norm() * m2.norm() / (4 * pi * std::pow(r.norm(), 4));
  CHECK((f - g).norm() <= 1e-7 * scale);
  // the overload with |r| known agrees to round-off
  CHECK((dipole::force(mu, m1, m2, r, r.norm()) - f).norm() <= 1e-14 * scale);
}

TEST_CASE("fixed dipoles: force = -grad energy (finite differences, all angles, 2D and 3D)") {
  for (int k = 0; k <= 48; ++k) {
    const double th = pi * k / 48;
    // 3D: moments tilted differently, r in a general direction
    check_gradient(V3(0.3, -0.2, 1.0), V3(-0.5, 0.4, 0.8),
                   V3(2.7 * V3(std::sin(th) * 0.6, std::sin(th) * 0.8, std::cos(th))));
    check_gradient(V3(0, 0, 1), V3(0, 0, 1), V3(3.1 * V3(std::sin(th), 0, std::cos(th))));
    // 2D in-plane
    check_gradient(V2(0.0, 1.0), V2(0.0, 1.0), V2(2.2 * V2(std::sin(th), std::cos(th))));
    check_gradient(V2(0.7, 0.2), V2(-0.3, 1.0), V2(2.2 * V2(std::sin(2 * th), std::cos(2 * th))));
  }
}

TEST_CASE("fixed dipoles: F_n and F_tau match Eqs. 2.19-2.20 with the physical signs") {
  const double mu = mu0, m = 5.6e-13, d = 3e-6;
  const V3 mm(0, 0, m);
  const double pref = 3 * mu / (4 * pi) * m * m / std::pow(d, 4);
  for (int k = 0; k <= 36; ++k) {
    const double th = pi * k / 36;
    const V3 er(std::sin(th), 0, std::cos(th)), eth(std::cos(th), 0, -std::sin(th));
    const V3 f = dipole::force(mu, mm, mm, V3(d * er));
    const double Fn = -pref * (3 * std::cos(th) * std::cos(th) - 1);  // Eq. 2.19
    const double Ft = -pref * std::sin(2 * th);                       // Eq. 2.20
    CHECK(f.dot(er) == doctest::Approx(Fn).epsilon(1e-12).scale(pref));
    CHECK(f.dot(eth) == doctest::Approx(Ft).epsilon(1e-12).scale(pref));
    CHECK(std::abs(f.y()) <= 1e-14 * pref);  // no azimuthal component
    // the half-angle form of Eq. 2.19
    CHECK(Fn == doctest::Approx(-pref * 0.5 * (3 * std::cos(2 * th) + 1)).epsilon(1e-12).scale(pref));
  }
  // aligned with the field: attraction (force on 2 points back to 1), twice the side-by-side repulsion
  CHECK(dipole::force(mu, mm, mm, V3(0, 0, d)).z() == doctest::Approx(-2 * pref).epsilon(1e-14));
  CHECK(dipole::force(mu, mm, mm, V3(d, 0, 0)).x() == doctest::Approx(pref).epsilon(1e-14));
  // tangential force turns the pair towards the field (theta decreases) for 0 < theta < 90 deg
  const V3 er(std::sin(0.5), 0, std::cos(0.5)), eth(std::cos(0.5), 0, -std::sin(0.5));
  CHECK(dipole::force(mu, mm, mm, V3(d * er)).dot(eth) < 0);
}

TEST_CASE("critical angle is arccos(1/sqrt 3) = 54.7356 deg, not the seed's 54.47 deg") {
  const V2 m(0, 1);
  auto fn = [&](double th) {
    const V2 e(std::sin(th), std::cos(th));
    return dipole::force(1.0, m, m, e).dot(e);
  };
  double a = 0.5, b = 1.2;  // F_n < 0 at a (attraction), > 0 at b (repulsion)
  REQUIRE(fn(a) < 0);
  REQUIRE(fn(b) > 0);
  for (int k = 0; k < 100; ++k) (fn(0.5 * (a + b)) < 0 ? a : b) = 0.5 * (a + b);
  const double deg = 0.5 * (a + b) * 180 / pi;
  CHECK(deg == doctest::Approx(std::acos(1 / std::sqrt(3.0)) * 180 / pi).epsilon(1e-12));
  CHECK(deg == doctest::Approx(54.7356103).epsilon(1e-9));
  CHECK(std::abs(deg - 54.47) > 0.26);
}

TEST_CASE("Newton's third law to round-off, any moments") {
  const V3 m1(0.3, -0.2, 1.0), m2(-0.5, 0.4, 0.8), r(1.1, -2.0, 0.7);
  const V3 f2 = dipole::force(mu0, m1, m2, r);       // on 2 from 1
  const V3 f1 = dipole::force(mu0, m2, m1, V3(-r));  // on 1 from 2
  CHECK((f1 + f2).norm() <= 4 * std::numeric_limits<double>::epsilon() * f2.norm());
  // the pair_loop evaluator returns the force on i exerted by j, d = x_j - x_i
  const V3 ms[2] = {m1, m2};
  const dipole::pair_evaluator<3, double> ev{mu0, ms};
  CHECK((ev(0, 1, r, r.norm()) - f1).norm() <= 4 * std::numeric_limits<double>::epsilon() * f2.norm());
}

TEST_CASE("torque vanishes for collinear moments (along r or both perpendicular), not in general") {
  const V3 r(0, 0, 2.0);
  CHECK(dipole::torque(mu0, V3(0, 0, 1), V3(0, 0, 2), r).norm() == 0.0);
  CHECK(dipole::torque(mu0, V3(1, 0, 0), V3(1, 0, 0), r).norm() == doctest::Approx(0.0));
  CHECK(dipole::torque(mu0, V3(0, 0, 1), V3(1, 0, 1), r).norm() > 0.0);
  // collinear moments along r: the force is purely radial
  const V3 f = dipole::force(mu0, V3(0, 0, 1), V3(0, 0, 1), V3(0, 0, 2));
  CHECK(f.head<2>().norm() == 0.0);
  CHECK(dipole::torque_z(mu0, V2(0, 1), V2(0, 1), V2(0, 2)) == 0.0);
  // the field of Eq. 2.16 on the axis and the equator
  CHECK(dipole::field(V3(0, 0, 1), V3(0, 0, 2)).z() == doctest::Approx(2.0 / (4 * pi * 8)));
  CHECK(dipole::field(V3(0, 0, 1), V3(2, 0, 0)).z() == doctest::Approx(-1.0 / (4 * pi * 8)));
}
