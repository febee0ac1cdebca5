// Head-on two-particle collisions against the analytic results (Hertz: Johnson, Contact Mechanics, 1985;
// linear spring-dashpot: the damped oscillator): Hertz contact time and maximum overlap (Johnson 1985) at 0.1
// of the critical step, the linear spring-dashpot restitution coefficient and contact time, and energy
// conservation of undamped elastic collisions.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <vector>

#include <mrfluid/dem/contact/critical_time_step.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/observe/energy_drift.hpp>

namespace {

template <int Dim>
using vec = Eigen::Matrix<double, Dim, 1>;

struct collision_result {
  double contact_time;
  double max_overlap;
  double separation_speed;  // relative speed after the contact
};

// Two equal spheres approach head-on along x with relative speed v0 from a gap g; the overlap
// history is sampled every step. Contact start and end are located by linear interpolation of
// the overlap's zero crossings (the overlap is linear in t there, to O(dt²) error in time), the
// maximum by a parabola through the three samples around it.
template <int Dim, class Law, class Integ>
collision_result collide(const Law& law, double R, double m, double v0, double gap, double dt, double tc,
                         typename mrfluid::dem_system<Dim, Law, Integ>::params prm = {}) {
  mrfluid::particle_set<Dim> p;
  vec<Dim> x0 = vec<Dim>::Constant(10.0), v = vec<Dim>::Zero();
  v[0] = 0.5 * v0;
  vec<Dim> x1 = x0;
  x1[0] += 2 * R + gap;
  p.add_with_mass(x0, R, m, v);
  p.add_with_mass(x1, R, m, -v);
  const mrfluid::periodic_box<Dim> box(vec<Dim>::Zero(), vec<Dim>::Constant(20.0), {});
  prm.allow_above_critical_time_step = true;  // the test chooses dt itself
  mrfluid::dem_system<Dim, Law, Integ> sys(p, box, law, Integ{}, prm);
  auto overlap = [&] {
    const auto& q = sys.particles();
    return 2 * R - box.minimum_image(q.position[0], q.position[1]).norm();
  };
  std::vector<double> t{0.0}, d{overlap()};
  const double t_end = 2 * gap / v0 + 3.0 * tc + 10 * dt;
  while (sys.time() < t_end) {
    sys.step(dt);
    t.push_back(sys.time());
    d.push_back(overlap());
  }
  std::size_t k0 = 0;
  while (d[k0 + 1] <= 0) ++k0;  // last sample before contact
  std::size_t k1 = k0 + 1;
  while (d[k1 + 1] > 0) ++k1;  // last sample in contact
  REQUIRE(k1 + 2 < d.size());
  const double t_start = t[k0] + (t[k0 + 1] - t[k0]) * (-d[k0]) / (d[k0 + 1] - d[k0]);
  const double t_stop = t[k1] + (t[k1 + 1] - t[k1]) * d[k1] / (d[k1] - d[k1 + 1]);
  const auto km = static_cast<std::size_t>(std::max_element(d.begin(), d.end()) - d.begin());
  const double a = d[km - 1], b = d[km], c = d[km + 1];
  const double dmax = b + (a - c) * (a - c) / (8.0 * (2.0 * b - a - c));  // parabola vertex
  const auto& q = sys.particles();
  const double sep = (q.velocity[1] - q.velocity[0]).norm();
  return {t_stop - t_start, dmax, sep};
}

constexpr double R = 1e-3;     // 1 mm spheres
constexpr double rho = 7.8e3;  // steel-like density
const double m = rho * 4.0 / 3.0 * 3.14159265358979323846 * R * R * R;

}  // namespace

TEST_CASE_TEMPLATE("Hertz head-on collision: contact time and max overlap within 1 % at 0.1 dt_cr", Integ,
                   mrfluid::central_difference, mrfluid::velocity_verlet) {
  const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});
  const double v0 = 0.5;
  const double Rs = R / 2, ms = m / 2;
  const double dmax = law.max_overlap(v0, Rs, ms), tc = law.contact_time(v0, Rs, ms);
  // the stiffest moment of this contact: S_n at the maximum overlap
  const double dt_cr = mrfluid::critical_time_step(law, Rs, ms, dmax);
  const double dt = 0.1 * dt_cr;
  CAPTURE(tc / dt);  // about 20 steps per contact
  for (int dim : {2, 3}) {
    CAPTURE(dim);
    const auto res = dim == 2 ? collide<2, mrfluid::hertz<>, Integ>(law, R, m, v0, 0.37 * dmax, dt, tc)
                              : collide<3, mrfluid::hertz<>, Integ>(law, R, m, v0, 0.37 * dmax, dt, tc);
    MESSAGE("Hertz dim " << dim << ": t_c err " << res.contact_time / tc - 1 << ", d_max err "
                         << res.max_overlap / dmax - 1 << ", e " << res.separation_speed / v0);
    // 1 % is the requirement; measured errors are ~0.1-0.3 % (second-order scheme,
    // ~20 steps per contact).
    CHECK(res.contact_time == doctest::Approx(tc).epsilon(0.01));
    CHECK(res.max_overlap == doctest::Approx(dmax).epsilon(0.01));
    CHECK(res.separation_speed == doctest::Approx(v0).epsilon(1e-3));  // elastic
  }
}

TEST_CASE_TEMPLATE("linear spring-dashpot: restitution and contact time within 1 %", Integ,
                   mrfluid::central_difference, mrfluid::velocity_verlet) {
  for (double e : {0.9, 0.5, 0.2}) {
    CAPTURE(e);
    const mrfluid::linear_spring_dashpot<> law({.stiffness = 1e4, .restitution = e});
    CHECK(law.restitution() == doctest::Approx(e).epsilon(1e-12));
    const double ms = m / 2;
    const double tc = law.contact_time(ms);
    // 0.01 dt_cr (~150 steps per contact): the damping force c δ' jumps from 0 to c v0 when the
    // contact opens, so the impulse of the first and last step carries an O(dt) error that
    // depends on where the contact starts within a step; at 0.1 dt_cr it reaches 2-4 % of e,
    // at 0.01 dt_cr up to 0.8 % (e = 0.2), at 0.005 dt_cr below 0.5 % (measured), inside 1 %.
    const double dt = 0.005 * mrfluid::critical_time_step(law, R / 2, ms, 1.0);
    const double v0 = 0.2;
    const auto res = collide<3, mrfluid::linear_spring_dashpot<>, Integ>(law, R, m, v0, 0.01 * R, dt, tc);
    MESSAGE("LSD e=" << e << ": t_c err " << res.contact_time / tc - 1 << ", e err "
                     << res.separation_speed / v0 / e - 1);
    CHECK(res.contact_time == doctest::Approx(tc).epsilon(0.01));
    CHECK(res.separation_speed / v0 == doctest::Approx(e).epsilon(0.01));
  }
}

TEST_CASE("Hertz with Tsuji damping: restitution independent of the impact speed, close to the target") {
  // The documented model's property: c = 2 sqrt(5/6) ζ sqrt(m* S_n(δ)) makes the problem
  // scale-free, so e does not depend on v0 (Tsuji et al. 1992), and the ζ(e) formula of the linear
  // law with the factor sqrt(5/6) lands close to the target e. Measured (dt = 0.01 dt_cr, see the
  // linear case for the O(dt) dashpot error): within 0.5 % of e for e = 0.9, 0.5, 0.2; tolerance
  // 2 % on the value (the relation is not exact for Hertz), 0.5 % across speeds.
  for (double target : {0.9, 0.5, 0.2}) {
    const double zeta = mrfluid::hertz<>::damping_ratio_for_restitution(target);
    const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3, .damping_ratio = zeta});
    std::vector<double> es;
    for (double v0 : {0.05, 0.5, 2.0}) {
      const double dmax = law.max_overlap(v0, R / 2, m / 2), tc = law.contact_time(v0, R / 2, m / 2);
      const double dt = 0.01 * mrfluid::critical_time_step(law, R / 2, m / 2, dmax);
      const auto res =
          collide<3, mrfluid::hertz<>, mrfluid::velocity_verlet>(law, R, m, v0, 0.3 * dmax, dt, tc);
      es.push_back(res.separation_speed / v0);
    }
    MESSAGE("Hertz + Tsuji damping, target e = " << target << ": e = " << es[0] << ", " << es[1] << ", "
                                                 << es[2]);
    CHECK(es[1] == doctest::Approx(es[0]).epsilon(0.005));
    CHECK(es[2] == doctest::Approx(es[0]).epsilon(0.005));
    CHECK(es[1] == doctest::Approx(target).epsilon(0.02));
  }
}

TEST_CASE("linear law: the analytic relations e(ζ) and t_c = π/ω_d") {
  const mrfluid::linear_spring_dashpot<> law({.stiffness = 2.0, .restitution = 0.3});
  const double z = law.damping_ratio();
  CHECK(z == doctest::Approx(-std::log(0.3) / std::sqrt(M_PI * M_PI + std::log(0.3) * std::log(0.3))));
  CHECK(law.contact_time(0.5) == doctest::Approx(M_PI / (2.0 * std::sqrt(1 - z * z))));
  CHECK(law.damping({0.1, 0.0, 1.0, 0.5}) == doctest::Approx(2 * z * 1.0));
}

TEST_CASE("undamped elastic collisions: energy error per collision at 0.1 dt_cr, and its convergence") {
  // Leapfrog/velocity Verlet are symplectic, but the Hertz force is not smooth where a contact
  // opens (F ~ δ^{3/2}), so each collision leaves an energy error whose sign depends on where the
  // contact starts within a step. Measured per collision at 0.1 dt_cr: ~1e-4 relative, falling
  // like dt^3 (below 1e-6 at ~0.01 dt_cr). This bounds the drift of plain stepping in collisional
  // systems (docs/dem.md); with collision sub-stepping they meet the 1e-6 drift criterion
  // (test_collision_substepping.cpp), and persistent contacts meet it plainly (below).
  const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});
  const double v0 = 0.5, Rs = R / 2, ms = m / 2;
  const double dmax = law.max_overlap(v0, Rs, ms), tc = law.contact_time(v0, Rs, ms);
  const double dt_cr = mrfluid::critical_time_step(law, Rs, ms, dmax);
  double worst_01 = 0, worst_0025 = 0;
  for (double g : {0.11, 0.37, 0.5, 0.83}) {
    const auto a =
        collide<3, mrfluid::hertz<>, mrfluid::velocity_verlet>(law, R, m, v0, g * dmax, 0.1 * dt_cr, tc);
    const auto b =
        collide<3, mrfluid::hertz<>, mrfluid::velocity_verlet>(law, R, m, v0, g * dmax, 0.025 * dt_cr, tc);
    worst_01 = std::max(worst_01, std::abs(a.separation_speed * a.separation_speed / (v0 * v0) - 1));
    worst_0025 = std::max(worst_0025, std::abs(b.separation_speed * b.separation_speed / (v0 * v0) - 1));
  }
  MESSAGE("energy error per Hertz collision: " << worst_01 << " at 0.1 dt_cr, " << worst_0025
                                               << " at 0.025 dt_cr");
  CHECK(worst_01 < 1e-3);            // measured ~2e-4
  CHECK(worst_0025 < worst_01 / 8);  // at least second order in dt (measured ~dt^3)
}

TEST_CASE_TEMPLATE("undamped persistent contacts conserve energy: drift < 1e-6 over 1e4 steps at 0.1 dt_cr",
                   Integ, mrfluid::velocity_verlet, mrfluid::central_difference) {
  // A periodic ring of 16 Hertz spheres, compressed by 1 % of R, with random velocities along
  // the ring: every contact stays closed, the force is smooth, the schemes are symplectic, so the
  // energy oscillates (O((ω dt)²)) but must not drift. Drift = the least-squares slope of E(t)
  // over the run, times its duration, relative to E(0) (observe/energy_drift.hpp); E = kinetic (synchronous
  // velocities: for central_difference the mean of the adjacent mid-step velocities) + elastic.
  const mrfluid::hertz<> law({.youngs_modulus = 2e8, .poisson_ratio = 0.3});
  constexpr int n = 16;
  const double spacing = 2 * R * (1 - 0.005);
  const double L = n * spacing;
  mrfluid::particle_set<2> p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < n; ++k)
    p.add_with_mass(vec<2>((k + 0.5) * spacing, 0.5 * L), R, m, vec<2>(0.01 * u(rng), 0));
  double mean = 0;
  for (const auto& v : p.velocity) mean += v.x() / n;
  for (auto& v : p.velocity) v.x() -= mean;
  const mrfluid::periodic_box<2> box(vec<2>::Zero(), vec<2>::Constant(L), {true, true});
  typename mrfluid::dem_system<2, mrfluid::hertz<>, Integ>::params prm;
  prm.characteristic_overlap = 0.02;  // above the largest overlap reached (about 0.012 R)
  mrfluid::dem_system<2, mrfluid::hertz<>, Integ> sys(p, box, law, Integ{}, prm);
  const double dt = sys.recommended_time_step();
  std::vector<double> t, e;
  std::vector<vec<2>> v_prev = sys.particles().velocity;
  double pe_prev = 0;  // elastic energy at the start of the step (CD: pairs with v_n)
  for (int s = 0; s < 10000; ++s) {
    if constexpr (std::is_same_v<Integ, mrfluid::central_difference>) v_prev = sys.particles().velocity;
    sys.step(dt);
    const double pe = sys.potential_energy();
    REQUIRE(sys.contacts() == n);
    double ke = 0;
    const auto& q = sys.particles();
    for (int k = 0; k < n; ++k) {
      vec<2> v = q.velocity[k];
      if constexpr (std::is_same_v<Integ, mrfluid::central_difference>) v = 0.5 * (v + v_prev[k]);
      ke += 0.5 * q.mass[k] * v.squaredNorm();
    }
    if constexpr (std::is_same_v<Integ, mrfluid::central_difference>) {
      // v = (v_{n-1/2} + v_{n+1/2}) / 2 is the velocity at t_n: pair it with the energy at x_n
      if (s > 0) t.push_back(sys.time() - dt), e.push_back(ke + pe_prev);
    } else {
      t.push_back(sys.time()), e.push_back(ke + pe);
    }
    pe_prev = pe;
  }
  mrfluid::energy_drift meter;
  double osc = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    meter.add(t[k], e[k]);
    osc = std::max(osc, std::abs(e[k] / e[0] - 1));
  }
  const double drift = meter.relative();
  MESSAGE("persistent contacts: drift " << drift << ", bounded oscillation " << osc);
  CHECK(drift < 1e-6);
}
