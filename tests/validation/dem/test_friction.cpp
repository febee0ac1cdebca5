// Frictional contacts against closed-form rigid-body results: a block on an incline (stick below
// tan θ = μ, slide above with a = g (sin θ - μ cos θ)); a sphere on an incline (rolling without
// slip, a = (5/7) g sin θ, or sliding with spin-up); the sliding-to-rolling transition of a sphere
// thrown with backspin; rolling resistance (a rolling sphere decelerates at (5/7) μ_r g and
// stops; an incline holds it below tan θ = μ_r); oblique impacts on a wall in the gross-sliding
// regime (Coulomb impulse, Maw, Barber & Fawcett 1981: Ψ2 = Ψ1 - 4χ) and in the sticking regime of
// the linear model (a tangential oscillator of frequency sqrt(k_t / ((2/7) m)) over the contact
// time π sqrt(m / k_n)); the energy balance (kinetic energy lost = slip work, without damping) and
// the angular momentum of a frictional pair collision.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

namespace {

using v3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;
constexpr double R = 1e-3;    // sphere radius [m]
constexpr double rho = 7800;  // steel-like [kg/m^3]
constexpr double E = 1e8;     // soft (a short test; the rigid-body results do not depend on E)
constexpr double nu = 0.3;
constexpr double g = 9.81;
const double mass = rho * 4.0 / 3.0 * pi * R * R * R;

using hertz_mindlin = mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>>;
using hertz_mindlin_rolling =
    mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>, mrfluid::elastic_plastic_rolling<>>;
using cundall_strack = mrfluid::frictional<mrfluid::linear_spring_dashpot<>, mrfluid::linear_tangential<>>;

// Particle-wall law for a rigid floor: hertz(particle, rigid), mindlin(particle, rigid); the same
// damping ratio for the normal, tangential and rolling dashpots (they only settle the start-up
// oscillations of the springs; the rigid-body results do not depend on them).
template <class Law>
Law floor_law(double mu, double damping, double mu_r = 0, double youngs = E) {
  const double inf = std::numeric_limits<double>::infinity();
  mrfluid::hertz<> normal({youngs, nu, damping}, {inf, nu});
  mrfluid::mindlin_tangential<> tangential({youngs, nu, mu, damping}, {inf, nu, mu});
  if constexpr (Law::has_rolling_resistance) {
    return Law(normal, tangential, mrfluid::elastic_plastic_rolling<>({mu_r, damping}));
  } else {
    return Law(normal, tangential);
  }
}

// One sphere on the floor y = 0 (a wall, normal +y) in a large closed box, at its static overlap
// under the normal load m g cos θ.
template <class Law, class Integ = mrfluid::central_difference>
struct on_floor {
  using system = mrfluid::dem_system<3, Law, Integ>;
  system sys;
  v3 gravity;

  on_floor(const Law& law, double theta, const v3& v0 = v3::Zero(), const v3& w0 = v3::Zero(),
           double inertia_factor = 1, Integ integ = {})
      : sys(make(law, theta, v0, w0, inertia_factor, std::move(integ))),
        gravity(g * std::sin(theta), -g * std::cos(theta), 0) {}

  static system make(const Law& law, double theta, const v3& v0, const v3& w0, double inertia_factor,
                     Integ integ) {
    const double k = law.normal().penalty_coefficient(R);
    const double overlap = std::pow(mass * g * std::cos(theta) / k, 2.0 / 3.0);
    mrfluid::particle_set<3> p;
    p.add_with_mass(v3(0, R - overlap, 0), R, mass, v0);
    p.omega[0] = w0;
    p.inertia[0] *= inertia_factor;
    const mrfluid::periodic_box<3> box(v3(-1, -1, -1), v3(1, 1, 1), {false, false, false});
    std::vector<mrfluid::flat_wall<3>> walls{mrfluid::flat_wall<3>::make(v3::Zero(), v3(0, 1, 0))};
    return system(p, box, law, law, walls, std::move(integ));
  }
  void add_gravity() { sys.particles().force[0] += mass * gravity; }
  // steps of dt to time t (the driver's forces between evaluate_contacts and finish_step)
  void run_to(double t, double dt) {
    if (!sys.forces_ready()) {
      sys.evaluate_initial_contacts();
      add_gravity();
      sys.complete_initial_forces();
    }
    while (sys.time() < t - 0.5 * dt) {
      sys.advance(dt);
      sys.evaluate_contacts();
      add_gravity();
      sys.finish_step(dt);
    }
  }
  [[nodiscard]] const mrfluid::particle_set<3>& particles() const { return sys.particles(); }
};

// The step: a tenth of the system's critical step (tangential spring included), rounded so that
// the run ends on the requested time.
template <class S>
double step_of(const S& s) {
  return 0.1 * s.sys.critical_time_step();
}

}  // namespace

TEST_CASE(
    "friction: a block on an incline sticks below tan(theta) = mu and slides above with a = g (sin - mu "
    "cos)") {
  const double mu = 0.4;
  // rotation locked (inertia x 1e9): a block, not a ball
  SUBCASE("stick: tan(theta) = mu / 2") {
    on_floor<hertz_mindlin> s(floor_law<hertz_mindlin>(mu, 0.5), std::atan(0.5 * mu), v3::Zero(), v3::Zero(),
                              1e9);
    const double dt = step_of(s);
    s.run_to(0.05, dt);
    // it creeps by the static tangential spring deflection only: F_t / k_t ~ 1e-3 R here
    CHECK(std::abs(s.particles().position[0].x()) < 1e-2 * R);
    CHECK(s.particles().velocity[0].norm() < 1e-4);
  }
  SUBCASE("slide: tan(theta) = 2 mu") {
    const double theta = std::atan(2 * mu);
    on_floor<hertz_mindlin> s(floor_law<hertz_mindlin>(mu, 0.5), theta, v3::Zero(), v3::Zero(), 1e9);
    const double dt = step_of(s);
    const double t = 0.02;
    s.run_to(t, dt);
    const double a = g * (std::sin(theta) - mu * std::cos(theta));
    // the start-up (the normal oscillation damped within ~50 contact periods, the spring reaching
    // the Coulomb limit) shifts the velocity by far less than 1e-3 of a t
    CHECK(s.particles().velocity[0].x() == doctest::Approx(a * t).epsilon(1e-3));
    CHECK(s.sys.contact_springs().slip_work() > 0);
  }
}

TEST_CASE("friction: a sphere on an incline rolls without slip (a = 5/7 g sin) or slides and spins up") {
  SUBCASE("rolling: mu > (2/7) tan(theta)") {
    const double theta = 20 * pi / 180, mu = 0.5;
    on_floor<hertz_mindlin> s(floor_law<hertz_mindlin>(mu, 0.5), theta);
    const double dt = step_of(s), t = 0.02;
    s.run_to(t, dt);
    const double v = 5.0 / 7.0 * g * std::sin(theta) * t;
    CHECK(s.particles().velocity[0].x() == doctest::Approx(v).epsilon(1e-3));
    // no slip: omega_z = -v / R (the contact point at rest), to the micro-slip of the spring
    CHECK(s.particles().omega[0].z() == doctest::Approx(-v / R).epsilon(2e-3));
  }
  SUBCASE("sliding: mu < (2/7) tan(theta)") {
    const double theta = 30 * pi / 180, mu = 0.05;
    on_floor<hertz_mindlin> s(floor_law<hertz_mindlin>(mu, 0.5), theta);
    const double dt = step_of(s), t = 0.02;
    s.run_to(t, dt);
    CHECK(s.particles().velocity[0].x() ==
          doctest::Approx(g * (std::sin(theta) - mu * std::cos(theta)) * t).epsilon(1e-3));
    // I dω/dt = -μ m g cos θ R  ->  ω = -(5/2) μ g cos θ t / R
    CHECK(s.particles().omega[0].z() ==
          doctest::Approx(-2.5 * mu * g * std::cos(theta) * t / R).epsilon(1e-3));
  }
}

TEST_CASE(
    "friction: a sphere thrown with backspin slides, then rolls at (5 v0 - 2 R w0) / 7 after 2 (v0 + R w0) / "
    "(7 mu g)") {
  const double mu = 0.3, v0 = 0.05, w0 = 0.02 / R;  // backspin: omega_z > 0 for motion along +x
  on_floor<hertz_mindlin> s(floor_law<hertz_mindlin>(mu, 0.5), 0.0, v3(v0, 0, 0), v3(0, 0, w0));
  const double dt = step_of(s);
  const double t_roll = 2 * (v0 + R * w0) / (7 * mu * g), v_roll = (5 * v0 - 2 * R * w0) / 7;
  // the transition: the contact point's slip velocity v + ω R falls linearly to zero
  double t_seen = -1;
  while (s.sys.time() < 2 * t_roll) {
    s.run_to(s.sys.time() + dt, dt);
    const auto& p = s.particles();
    if (t_seen < 0 && p.velocity[0].x() + p.omega[0].z() * R < 1e-3 * (v0 + R * w0)) t_seen = s.sys.time();
  }
  // located where the slip is 0.1 % of its start: 0.999 t_roll, to the step
  CHECK(t_seen == doctest::Approx(0.999 * t_roll).epsilon(2e-3));
  CHECK(s.particles().velocity[0].x() == doctest::Approx(v_roll).epsilon(1e-3));
  CHECK(s.particles().omega[0].z() == doctest::Approx(-v_roll / R).epsilon(2e-3));
}

TEST_CASE(
    "rolling resistance: a rolling sphere decelerates at (5/7) mu_r g and stops; an incline holds it below "
    "tan = mu_r") {
  const double mu = 0.5, mu_r = 0.05;
  SUBCASE("deceleration and stop") {
    const double v0 = 0.02;
    on_floor<hertz_mindlin_rolling> s(floor_law<hertz_mindlin_rolling>(mu, 0.5, mu_r), 0.0, v3(v0, 0, 0),
                                      v3(0, 0, -v0 / R));
    const double dt = step_of(s), a = 5.0 / 7.0 * mu_r * g, t_stop = v0 / a;
    s.run_to(0.5 * t_stop, dt);
    CHECK(s.particles().velocity[0].x() == doctest::Approx(0.5 * v0).epsilon(2e-3));
    s.run_to(1.5 * t_stop, dt);
    // at rest: the elastic-plastic spring holds it (a constant-torque model would chatter)
    CHECK(std::abs(s.particles().velocity[0].x()) < 1e-3 * v0);
    CHECK(std::abs(s.particles().omega[0].z()) * R < 1e-3 * v0);
  }
  SUBCASE(
      "incline: held at tan(theta) = mu_r / 2, rolls at (5/7) g (sin - mu_r cos) at tan(theta) = 2 mu_r") {
    on_floor<hertz_mindlin_rolling> held(floor_law<hertz_mindlin_rolling>(mu, 0.5, mu_r),
                                         std::atan(0.5 * mu_r));
    const double dt = step_of(held);
    held.run_to(0.1, dt);  // the rolling spring's start-up oscillation (period ~10 ms) decays
    CHECK(held.particles().velocity[0].norm() < 1e-5);
    const double theta = std::atan(2 * mu_r);
    on_floor<hertz_mindlin_rolling> rolls(floor_law<hertz_mindlin_rolling>(mu, 0.5, mu_r), theta);
    rolls.run_to(0.02, dt);
    CHECK(rolls.particles().velocity[0].x() ==
          doctest::Approx(5.0 / 7.0 * g * (std::sin(theta) - mu_r * std::cos(theta)) * 0.02).epsilon(2e-3));
  }
}

namespace {

// A free sphere (no gravity) hitting the floor with normal speed vn and tangential speed vt (no
// spin): velocities after the contact, and the energy bookkeeping.
struct impact_result {
  v3 velocity, omega;
  double kinetic_before, kinetic_after, slip_work;
};

template <class Law, class Integ = mrfluid::central_difference>
impact_result impact(const Law& law, double vn, double vt, double dt_fraction = 0.02, Integ integ = {}) {
  mrfluid::particle_set<3> p;
  p.add_with_mass(v3(0, R * 1.0001, 0), R, mass, v3(vt, -vn, 0));
  const mrfluid::periodic_box<3> box(v3(-1, -1, -1), v3(1, 1, 1), {false, false, false});
  std::vector<mrfluid::flat_wall<3>> walls{mrfluid::flat_wall<3>::make(v3::Zero(), v3(0, 1, 0))};
  mrfluid::dem_system<3, Law, Integ> sys(p, box, law, law, walls, std::move(integ));
  const double ke0 = sys.kinetic_energy();
  const double dt = dt_fraction * sys.critical_time_step();
  bool touched = false;
  for (int k = 0; k < 100000000; ++k) {
    sys.step(dt);
    if (sys.contacts() > 0) touched = true;
    if (touched && sys.contacts() == 0) break;
  }
  REQUIRE(touched);
  return {sys.particles().velocity[0], sys.particles().omega[0], ke0, sys.kinetic_energy(),
          sys.contact_springs().slip_work()};
}

}  // namespace

TEST_CASE(
    "oblique impact, gross sliding (Hertz-Mindlin): the Coulomb impulse, Psi2 = Psi1 - 4 chi (Maw et al. "
    "1981)") {
  // Elastic Hertz (e = 1): the normal impulse is 2 m vn. When the contact slides throughout (here
  // vt / vn = 2 > (7/2) mu (1 + e) = 0.7 and 6 G* vt / (mu E* vn) > 1: it slides from the first
  // instant), the tangential impulse is mu times it: vt' = vt - 2 mu vn and
  // omega_z' = -(5/2) 2 mu vn / R. In Maw, Barber & Fawcett's normalised angles
  // (Psi = 2 (1 - nu) / (2 - nu) * v_c / (mu vn), chi = (1 - nu) / (2 - nu) (1 + m R^2 / I)) this is
  // their gross-sliding branch Psi2 = Psi1 - 4 chi. The torque's lever arm is R - δ, not R: E =
  // 1e10 keeps δ_max / R at 1.5e-3, and the spin within 1e-3 of the rigid-body value.
  const double mu = 0.1, vn = 0.1, vt = 0.2;
  const auto law = floor_law<hertz_mindlin>(mu, 0.0, 0.0, 1e10);
  const auto r = impact(law, vn, vt);
  CHECK(r.velocity.y() == doctest::Approx(vn).epsilon(1e-4));  // elastic rebound
  CHECK(r.velocity.x() == doctest::Approx(vt - 2 * mu * vn).epsilon(1e-4));
  CHECK(r.omega.z() == doctest::Approx(-5 * mu * vn / R).epsilon(1e-3));
  const double kappa = 2 * (1 - nu) / (2 - nu), chi = 0.5 * kappa * 3.5;
  const double psi1 = kappa * vt / (mu * vn);
  const double psi2 = kappa * (r.velocity.x() + r.omega.z() * R) / (mu * vn);
  CHECK(psi2 == doctest::Approx(psi1 - 4 * chi).epsilon(1e-3));
  // without damping the kinetic energy lost is the work of the Coulomb slip
  CHECK(r.kinetic_before - r.kinetic_after == doctest::Approx(r.slip_work).epsilon(2e-3));
}

TEST_CASE(
    "oblique impact, sticking (Cundall-Strack): the contact point's velocity turns by cos(pi sqrt(7 k_t / (2 "
    "k_n)))") {
  // Linear normal spring (elastic): contact time pi sqrt(m / k_n). With mu large the contact point
  // sticks and is a tangential oscillator of mass (2/7) m (translation plus rotation) on k_t,
  // starting at v_c0: it leaves with v_c0 cos(omega_t t_c), omega_t t_c = pi sqrt(7 k_t / (2 k_n)).
  // The lever arm R - δ instead of R changes (2/7) m by O(δ/R) = 1e-4 here. With mu this large the
  // tangential force does not fall to zero with the normal one: it stops within the last step,
  // a first-order error of at most omega_t dt <= 2 * 0.005 = 1e-2 of v_c0 (measured: 5e-5 to 3.4e-4
  // of v_c0 at this step, up to 0.9 % at four times it).
  const double kn = 2e3;  // δ_max = vn sqrt(m / kn) ~ 1e-4 R
  for (const double ratio : {0.5, 2.0 / 7.0, 0.1}) {
    CAPTURE(ratio);
    const cundall_strack law({{kn}, {ratio * kn, 1e3}});
    const double vn = 5e-4, vt = 2e-4;
    const auto r = impact(law, vn, vt, 0.005);
    const double vc = r.velocity.x() + r.omega.z() * R;
    const double expected = vt * std::cos(pi * std::sqrt(3.5 * ratio));
    CHECK(std::abs(vc - expected) < 1e-2 * vt);
    CHECK(r.velocity.y() == doctest::Approx(vn).epsilon(1e-4));
  }
}

TEST_CASE(
    "friction energy: without damping the kinetic energy lost in a collision equals the slip work, "
    "converging with dt") {
  // Cundall-Strack, elastic normal spring, undamped tangential spring, mu = 0.3: the contact
  // sticks, then slides (the slip takes 23 % of the kinetic energy); the energy left in the
  // tangential spring when the contact opens is zero (the Coulomb limit goes to zero with the
  // normal force). The balance is exact as dt -> 0; the discrete slip work (mu F_n |Δξ| per step)
  // is first order in dt: the error halves with the step (measured 1.7e-3, 8.9e-4, 4.5e-4).
  const cundall_strack law({{2e3}, {0.5 * 2e3, 0.3}});
  double previous = 0;
  for (const double frac : {0.04, 0.02, 0.01}) {
    const auto r = impact(law, 5e-4, 1e-3, frac);
    const double error = std::abs(r.kinetic_before - r.kinetic_after - r.slip_work) / r.kinetic_before;
    CAPTURE(frac);
    CAPTURE(error);
    CHECK(r.slip_work > 0.1 * r.kinetic_before);
    CHECK(error < 2e-3);
    if (previous > 0) CHECK(error < 0.6 * previous);
    previous = error;
  }
}

TEST_CASE(
    "friction: an oblique pair collision with spin conserves linear and angular momentum to round-off") {
  mrfluid::particle_set<3> p;
  p.add_with_mass(v3(0, 0, 0), R, mass, v3(0.01, 0.004, -0.002));
  p.add_with_mass(v3(2.2 * R, 0.6 * R, 0.3 * R), 0.8 * R, 0.5 * mass, v3(-0.01, 0, 0.003));
  p.omega[0] = v3(5, -3, 20), p.omega[1] = v3(-7, 11, 2);
  const mrfluid::periodic_box<3> box(v3(-1, -1, -1), v3(1, 1, 1), {false, false, false});
  const hertz_mindlin_rolling law({{E, nu}, {E, nu, 0.3, 0.2}, {0.05, 0.1}});
  mrfluid::dem_system<3, hertz_mindlin_rolling> sys(p, box, law);
  const auto momenta = [&] {
    const auto& q = sys.particles();
    v3 linear = v3::Zero(), angular = v3::Zero();
    for (std::size_t i = 0; i < 2; ++i) {
      linear += q.mass[i] * q.velocity[i];
      angular += q.mass[i] * q.position[i].cross(q.velocity[i]) + q.inertia[i] * q.omega[i];
    }
    return std::pair{linear, angular};
  };
  const auto [l0, a0] = momenta();
  const double dt = 0.05 * sys.critical_time_step();
  bool touched = false;
  for (int k = 0; k < 10000000; ++k) {
    sys.step(dt);
    if (sys.contacts() > 0) touched = true;
    if (touched && sys.contacts() == 0) break;
  }
  REQUIRE(touched);
  const auto [l1, a1] = momenta();
  // free flight before and after: x × v is then a constant; the collision's torques balance the
  // moment of the contact force exactly (lever arms l_i + l_j = r), so only round-off remains
  CHECK((l1 - l0).norm() < 1e-13 * l0.norm());
  CHECK((a1 - a0).norm() < 1e-10 * a0.norm());
  // and friction did act: the spins changed
  CHECK((sys.particles().omega[0] - v3(5, -3, 20)).norm() > 1e-3);
}

TEST_CASE(
    "friction in 2D (a monolayer of spheres, spin about z): rolling down a slope and the backspin "
    "transition") {
  using v2 = Eigen::Vector2d;
  using law_t = hertz_mindlin;
  const auto run = [](double theta, double mu, const v2& v0, double w0, double t_end) {
    const auto law = floor_law<law_t>(mu, 0.5);
    const double k = law.normal().penalty_coefficient(R);
    const double overlap = std::pow(mass * g * std::cos(theta) / k, 2.0 / 3.0);
    mrfluid::particle_set<2> p;
    p.add_with_mass(v2(0, R - overlap), R, mass, v0);
    p.omega[0] = w0;
    const mrfluid::periodic_box<2> box(v2(-1, -1), v2(1, 1), {false, false});
    std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2::Zero(), v2(0, 1))};
    mrfluid::dem_system<2, law_t> sys(p, box, law, law, walls);
    const v2 gravity(g * std::sin(theta), -g * std::cos(theta));
    const double dt = 0.1 * sys.critical_time_step();
    sys.evaluate_initial_contacts();
    sys.particles().force[0] += mass * gravity;
    sys.complete_initial_forces();
    while (sys.time() < t_end - 0.5 * dt) {
      sys.advance(dt);
      sys.evaluate_contacts();
      sys.particles().force[0] += mass * gravity;
      sys.finish_step(dt);
    }
    return std::pair{sys.particles().velocity[0], sys.particles().omega[0]};
  };
  // rolling without slip: a = (5/7) g sin(theta), omega = -v / R (the 3D tolerances, same reasons)
  const double theta = 20 * pi / 180, t = 0.02;
  const auto [v, w] = run(theta, 0.5, v2::Zero(), 0.0, t);
  CHECK(v.x() == doctest::Approx(5.0 / 7.0 * g * std::sin(theta) * t).epsilon(1e-3));
  CHECK(w == doctest::Approx(-v.x() / R).epsilon(2e-3));
  // backspin on a flat: rolls at (5 v0 - 2 R w0) / 7 once 2 (v0 + R w0) / (7 mu g) has passed
  const double mu = 0.3, v0 = 0.05, w0 = 0.02 / R;
  const double t_roll = 2 * (v0 + R * w0) / (7 * mu * g);
  const auto [vb, wb] = run(0.0, mu, v2(v0, 0), w0, 2 * t_roll);
  CHECK(vb.x() == doctest::Approx((5 * v0 - 2 * R * w0) / 7).epsilon(1e-3));
  CHECK(wb == doctest::Approx(-vb.x() / R).epsilon(2e-3));
}

TEST_CASE(
    "Chung & Ooi (2011) Test 4: oblique impacts of an aluminium oxide sphere on a rigid plane, 5-85 "
    "degrees") {
  // Chung & Ooi, Granular Matter 13:643 (2011), Test 4: R = 2.5 mm, rho = 4000 kg/m^3,
  // E = 380 GPa, nu = 0.23, mu = 0.092, a resultant speed of 3.9 m/s at incident angles 5-85
  // degrees, against a rigid plane; Hertz-Mindlin, elastic. Reference: their figures' curves as
  // digitised in the Kratos Multiphysics DEM benchmark suite (DEMApplication, Chung-Ooi test 4
  // paper data): the tangential restitution coefficient v_t'/v_t of the centre, the rebound spin
  // [rad/s] and the rebound angle of the contact patch [degrees].
  struct point {
    double angle, e_t, omega, rebound;
  };
  const point reference[] = {
      {5.17, 0.9481, -19.27, 3.76},   {10.16, 0.6870, -213.0, -1.56}, {14.99, 0.6244, -377.8, -5.54},
      {20.06, 0.6161, -510.6, -7.54}, {25.05, 0.6343, -599.4, -7.54}, {30.12, 0.6837, -616.5, -3.55},
      {35.03, 0.7372, -582.3, 3.43},  {40.02, 0.7809, -544.8, 11.57}, {50.0, 0.8451, -457.0, 29.35},
      {59.98, 0.8929, -357.5, 47.79}, {69.96, 0.9316, -246.2, 64.58}, {80.02, 0.9662, -126.3, 78.70},
      {85.01, 0.9827, -63.1, 84.52}};
  const double r = 2.5e-3, density = 4000, v = 3.9, inf = std::numeric_limits<double>::infinity();
  const hertz_mindlin law(mrfluid::hertz<>({3.8e11, 0.23}, {inf, 0.23}),
                          mrfluid::mindlin_tangential<>({3.8e11, 0.23, 0.092}, {inf, 0.23, 0.092}));
  const double m = density * 4.0 / 3.0 * pi * r * r * r;
  for (const point& ref : reference) {
    // the digitised angles are within 0.2 degrees of the nominal 5, 10, ... 85
    const double theta = std::round(ref.angle / 5) * 5 * pi / 180;
    const double vn = v * std::cos(theta), vt = v * std::sin(theta);
    mrfluid::particle_set<3> p;
    p.add_with_mass(v3(0, r * 1.00001, 0), r, m, v3(vt, -vn, 0));
    const mrfluid::periodic_box<3> box(v3(-1, -1, -1), v3(1, 1, 1), {false, false, false});
    std::vector<mrfluid::flat_wall<3>> walls{mrfluid::flat_wall<3>::make(v3::Zero(), v3(0, 1, 0))};
    mrfluid::dem_system<3, hertz_mindlin> sys(p, box, law, law, walls);
    const double dt = 0.01 * sys.critical_time_step();
    bool touched = false;
    for (int k = 0; k < 10000000 && !(touched && sys.contacts() == 0); ++k) {
      sys.step(dt);
      touched = touched || sys.contacts() > 0;
    }
    REQUIRE(touched);
    const auto& q = sys.particles();
    const double vc = q.velocity[0].x() + q.omega[0].z() * r;  // the contact patch's tangential speed
    CAPTURE(ref.angle);
    // Tolerances: what reading a printed curve allows (~0.005 in e_t, ~5 rad/s, ~0.5 degree), twice
    // that where the curves are steepest (10-15 degrees: the stick-slip transition); measured
    // worst: 0.010, 8.7 rad/s, 1.0 degree, all at 10 degrees.
    CHECK(std::abs(q.velocity[0].x() / vt - ref.e_t) < 0.015);
    CHECK(std::abs(q.omega[0].z() - ref.omega) < 10.0);
    CHECK(std::abs(std::atan(vc / q.velocity[0].y()) * 180 / pi - ref.rebound) < 1.5);
  }
}

TEST_CASE(
    "friction with collision sub-stepping (respa<velocity_verlet>, M = 8): rolling, and the Coulomb "
    "impulse") {
  // The contact torques are held and sub-stepped like the contact forces (dem/collision_substepping.hpp);
  // gravity is a slow force kicking at the outer step. The same closed forms and tolerances as the
  // single-step tests above.
  using respa = mrfluid::respa<mrfluid::velocity_verlet>;
  const double theta = 20 * pi / 180;
  on_floor<hertz_mindlin, respa> s(floor_law<hertz_mindlin>(0.5, 0.5), theta, v3::Zero(), v3::Zero(), 1,
                                   respa(8));
  const double dt = 8 * step_of(s), t = 0.02;  // the critical-step check applies to dt / M
  s.run_to(t, dt);
  const double v = 5.0 / 7.0 * g * std::sin(theta) * t;
  CHECK(s.particles().velocity[0].x() == doctest::Approx(v).epsilon(1e-3));
  CHECK(s.particles().omega[0].z() == doctest::Approx(-v / R).epsilon(2e-3));
  CHECK(s.sys.integrator().active_particles() == 1);
  const double mu = 0.1, vn = 0.1, vt = 0.2;
  const auto r = impact(floor_law<hertz_mindlin>(mu, 0.0, 0.0, 1e10), vn, vt, 0.16, respa(8));
  CHECK(r.velocity.y() == doctest::Approx(vn).epsilon(1e-4));
  CHECK(r.velocity.x() == doctest::Approx(vt - 2 * mu * vn).epsilon(1e-4));
  CHECK(r.omega.z() == doctest::Approx(-5 * mu * vn / R).epsilon(1e-3));
  CHECK(r.kinetic_before - r.kinetic_after == doctest::Approx(r.slip_work).epsilon(2e-3));
}
