// The integrators' update formulas, one step at a time, against hand evaluation.
#include <doctest/doctest.h>

#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

using v2 = Eigen::Vector2d;

TEST_CASE("central_difference: Eq. 2.9 start, then Eq. 2.6 / 2.7 with variable steps and damping") {
  mrfluid::particle_set<2> p;
  const double m = 2.0, c = 0.5, u0 = 0.3;
  p.add_with_mass(v2(1.0, 0.0), 0.1, m, v2(u0, 0.0));
  p.damping[0] = c;
  p.force[0] = v2(0.8, 0.0);
  p.torque[0] = 0.2;
  p.angular_damping[0] = 0.01;
  const double I = p.inertia[0];
  mrfluid::central_difference cd;
  const double dt1 = 0.1, dt2 = 0.15;
  cd.pre_force(p, dt1);
  // Eq. 2.9 (with the initial velocity u'_0 in place of the printed u_0)
  const double v_half = u0 + (0.8 - c * u0) / m * dt1 / 2;
  CHECK(p.velocity[0].x() == doctest::Approx(v_half).epsilon(1e-15));
  CHECK(p.position[0].x() == doctest::Approx(1.0 + dt1 * v_half).epsilon(1e-15));
  CHECK(p.omega[0] == doctest::Approx((0.2 - 0.0) / I * dt1 / 2).epsilon(1e-15));
  cd.post_force(p, dt1);
  p.force[0] = v2(-0.4, 0.0);  // F_1
  cd.pre_force(p, dt2);
  // Eq. 2.6 with Δt_n = dt1, Δt_{n+1} = dt2, Δt_{n+1/2} = (dt1 + dt2)/2
  const double v_3half = ((2 * m - c * dt1) * v_half + 2 * 0.5 * (dt1 + dt2) * (-0.4)) / (2 * m + c * dt2);
  CHECK(p.velocity[0].x() == doctest::Approx(v_3half).epsilon(1e-15));
  CHECK(p.position[0].x() == doctest::Approx(1.0 + dt1 * v_half + dt2 * v_3half).epsilon(1e-15));
  CHECK(cd.previous_time_step() == dt2);
  cd.reset();
  CHECK_FALSE(cd.started());
}

TEST_CASE("velocity_verlet: kick-drift-kick with the damping of Eq. 2.1") {
  mrfluid::particle_set<2> p;
  const double m = 2.0, c = 0.5, v0 = 0.3, dt = 0.1;
  p.add_with_mass(v2(1.0, 0.0), 0.1, m, v2(v0, 0.0));
  p.damping[0] = c;
  p.force[0] = v2(0.8, 0.0);
  mrfluid::velocity_verlet vv;
  vv.pre_force(p, dt);
  const double vh = v0 + dt / (2 * m) * (0.8 - c * v0);
  CHECK(p.position[0].x() == doctest::Approx(1.0 + dt * vh).epsilon(1e-15));
  p.force[0] = v2(-0.4, 0.0);
  vv.post_force(p, dt);
  CHECK(p.velocity[0].x() ==
        doctest::Approx((vh + dt / (2 * m) * (-0.4)) / (1 + c * dt / (2 * m))).epsilon(1e-15));
}
