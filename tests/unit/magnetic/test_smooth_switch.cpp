// The smooth switch of the dipole interaction (dipole::smooth_switch; fixed_dipole and
// mutual_dipole's params.switch_start) and the mutual model's extrapolated warm start
// (params.predictor_order): the switched forces are the gradient of the switched energy, they
// vanish smoothly at r_c, an undamped pair crossing r_c conserves its energy with the switch (and
// jumps without), the predictor leaves the moments unchanged to the tolerance while saving
// sweeps on a smoothly moving packing, and a checkpoint restarts the predictor bit for bit.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <vector>

#include <mrfluid/core/errors.hpp>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/cell_list.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/magnetic/dipole.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>

using namespace mrfluid;
using V3 = Eigen::Vector3d;
namespace fs = std::filesystem;

namespace {
constexpr double R = 1.5e-6, rc = 4 * R;

magnetic_properties<3> props() {
  auto mp = magnetic_properties<3>::seed();
  mp.mu_p = 2000 * mp.mu_f;  // beta ~ 1: strongly coupled moments
  return mp;
}

// Every pair of a small set (each once), for the models' pair loops.
std::vector<index_pair> all_pairs(std::size_t n) {
  std::vector<index_pair> pairs;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) pairs.push_back({i, j});
  return pairs;
}

const periodic_box<3> open_box(V3::Constant(-1e-3), V3::Constant(1e-3), {false, false, false});

particle_set<3> three_spheres(const V3& third) {
  particle_set<3> p;
  p.add(V3(0, 0, 0), R, 7000.0);
  p.add(V3(2.3 * R, 0.4 * R, 0.9 * R), R, 7000.0);
  p.add(third, R, 7000.0);
  return p;
}

// -grad of energy_of(particles) with respect to the third sphere's position, by central differences
template <class Energy>
V3 minus_gradient_at_third(const particle_set<3>& p, double e, Energy&& energy_of) {
  V3 g;
  for (int a = 0; a < 3; ++a) {
    particle_set<3> q1 = p, q2 = p;
    q1.position[2][a] += e;
    q2.position[2][a] -= e;
    g[a] = -(energy_of(q1) - energy_of(q2)) / (2 * e);
  }
  return g;
}

// The mutual moments of p (tight tolerance) and U = -(mu_f / 2) sum_i m_i . H0, the energy of
// linear induced dipoles whose gradient the pair forces at the converged moments are.
template <class Model>
double induced_energy(Model& model, particle_set<3>& p) {
  for (auto& m : p.moment) m.setZero();
  model.update_moments(p, open_box, all_pairs(p.size()));
  double u = 0;
  for (const auto& m : p.moment) u += m.dot(model.parameters().magnetic.H0);
  return -0.5 * model.parameters().magnetic.mu_f * u;
}
}  // namespace

TEST_CASE("smooth_switch: S and S' are 1 and 0 at r_s, 0 and 0 at r_c, S' is dS/dr") {
  const dipole::smooth_switch<double> sw{3.0, 4.0};
  CHECK(sw.value(3.0) == 1.0);
  CHECK(sw.value(4.0) == 0.0);
  CHECK(sw.slope(3.0) == 0.0);
  CHECK(sw.slope(4.0) == 0.0);
  for (double r : {3.1, 3.5, 3.77, 3.95}) {
    const double e = 1e-6, fd = (sw.value(r + e) - sw.value(r - e)) / (2 * e);
    CHECK(sw.slope(r) == doctest::Approx(fd).epsilon(1e-8));  // central difference: O(e^2) ~ 1e-12
  }
  CHECK(sw.value(3.5) == doctest::Approx(0.5).epsilon(1e-15));  // symmetric about the middle
}

TEST_CASE("switched dipole force: minus the gradient of the switched energy; the sharp force inside r_s") {
  const dipole::smooth_switch<double> sw{0.75 * rc, rc};
  const double mu = props().mu_f;
  const V3 m1(1e-13, -4e-14, 5e-13), m2(-3e-14, 2e-13, 4e-13);
  // the force on 2 is -grad_r2 (S U); central differences of the energy in each direction
  for (double r : {3.05 * R, 3.2 * R, 3.5 * R, 3.9 * R}) {
    const V3 d = r * V3(0.36, -0.48, 0.8);
    const V3 f = dipole::switched_force(mu, m1, m2, d, d.norm(), sw);
    V3 fd;
    const double e = 1e-6 * R;
    for (int a = 0; a < 3; ++a) {
      V3 dp = d, dm = d;
      dp[a] += e;
      dm[a] -= e;
      fd[a] = -(dipole::switched_energy(mu, m1, m2, dp, sw) - dipole::switched_energy(mu, m1, m2, dm, sw)) /
              (2 * e);
    }
    // O(e^2 / r^2) ~ 1e-13 truncation, round-off ~ 1e-16 / 1e-6 = 1e-10 of the force's scale
    CHECK((f - fd).norm() <= 1e-8 * f.norm());
  }
  const V3 d = 2.9 * R * V3(0.6, 0.0, 0.8);  // inside r_s = 3 R: the sharp force, to the bit
  CHECK(dipole::switched_force(mu, m1, m2, d, d.norm(), sw) == dipole::force(mu, m1, m2, d, d.norm()));
}

TEST_CASE(
    "fixed_dipole with a switch: unchanged inside r_s, vanishing smoothly at r_c, the gradient of its "
    "energy") {
  using model_t = fixed_dipole<3>;
  const model_t sharp({props(), 4.0, 0.0});
  model_t::params sp{{props(), 4.0, 0.0}};
  sp.switch_start = 0.75;
  const model_t switched(sp);
  const auto pairs = all_pairs(2);
  const auto force_at = [&](const model_t& m, double r) {
    particle_set<3> p;
    p.add(V3(0, 0, 0), R, 7000.0);
    p.add(r * V3(0.6, 0.0, 0.8), R, 7000.0);
    model_t copy = m;
    copy.update_moments(p, open_box, pairs);
    copy.accumulate_forces(p, open_box, pairs);
    return p.force[1];
  };
  CHECK(force_at(switched, 2.5 * R) == force_at(sharp, 2.5 * R));
  // just inside r_c the sharp force is at full strength; the switched one vanishes linearly in the
  // distance to r_c (S ~ 3 (1 - t)^2, S' ~ 6 (1 - t) / w, w = r_c - r_s: the S' U term leads), so
  // a tenth of the distance gives a tenth of the force: the force is continuous at r_c
  const auto ratio = [&](double gap) {
    const double r = rc * (1 - gap);
    return force_at(switched, r).norm() / force_at(sharp, r).norm();
  };
  CHECK(ratio(1e-3) < 0.05);  // 2 (1 - t) r / w = 2 (4e-3) 4 = 0.03 for F ~ 3 U / r
  CHECK(ratio(1e-4) / ratio(1e-3) == doctest::Approx(0.1).epsilon(0.05));
  CHECK(force_at(switched, rc * (1 + 1e-9)).norm() == 0.0);
  // the total energy's gradient: three spheres, the third moved through the switch zone
  for (double x : {2.5, 3.3, 3.8}) {
    particle_set<3> p = three_spheres(V3(x * R, 1.1 * R, -0.7 * R));
    model_t m = switched;
    m.update_moments(p, open_box, all_pairs(3));
    m.accumulate_forces(p, open_box, all_pairs(3));
    const V3 fd = minus_gradient_at_third(
        p, 1e-6 * R, [&](const particle_set<3>& q) { return m.energy(q, open_box, all_pairs(3)); });
    for (int a = 0; a < 3; ++a)
      CHECK(p.force[2][a] == doctest::Approx(fd[a]).epsilon(1e-7).scale(1e-8 * p.force[2].norm()));
  }
}

TEST_CASE(
    "mutual_dipole with a switch: the forces at converged moments are the gradient of the induced energy") {
  // U = -(mu_f / 2) sum m_i . H0 for linear induced dipoles with the symmetric switched tensor;
  // a solve to 1e-13 leaves an energy error ~ 1e-13 of U, far below the difference quotient's 1e-8
  using model_t = mutual_dipole<3>;
  for (double s : {1.0, 0.75}) {
    model_t::params mp{{props(), 4.0, 0.0}, on_failure::throw_error};
    mp.switch_start = s;
    model_t model(mp, gauss_seidel{{1e-13, 500}});
    for (double x : {2.6, 3.4, 3.85}) {
      particle_set<3> p = three_spheres(V3(x * R, 1.1 * R, -0.7 * R));
      induced_energy(model, p);
      p.force.assign(3, V3::Zero());
      model.accumulate_forces(p, open_box, all_pairs(3));
      const V3 fd = minus_gradient_at_third(p, 1e-5 * R, [&](const particle_set<3>& q) {
        particle_set<3> c = q;
        return induced_energy(model, c);
      });
      CAPTURE(s);
      CAPTURE(x);
      for (int a = 0; a < 3; ++a)
        CHECK(p.force[2][a] == doctest::Approx(fd[a]).epsilon(1e-6).scale(1e-7 * p.force[2].norm()));
    }
  }
}

TEST_CASE("switch: an undamped pair that crosses r_c keeps its energy with the switch and jumps without") {
  // Two free spheres flying apart through r_c along a tilted line (velocity Verlet, no contact):
  // E = kinetic + magnetic energy before (at 3 R) and after (beyond r_c). The sharp cutoff loses
  // |U(r_c)| at the crossing; the switch keeps E to the integrator's O(dt^2) error.
  const auto run = [](double switch_start) {
    using stepper_t = coupled_stepper<no_lattice<3>, no_collision, hertz<>, fixed_dipole<3>, velocity_verlet,
                                      no_hydrodynamics>;
    const periodic_box<3> box(V3::Zero(), V3::Constant(40 * R), {true, true, true});
    particle_set<3> p;
    const V3 dir = V3(0.3, 0.2, 0.9).normalized();
    // 0.5 m/s each: kinetic energy 2.5e-14 J, far above |U(3 R)| ~ 5e-16 J, so the pair escapes
    p.add_with_mass(V3::Constant(20 * R) - 1.5 * R * dir, R, 1e-13, -0.5 * dir);
    p.add_with_mass(V3::Constant(20 * R) + 1.5 * R * dir, R, 1e-13, 0.5 * dir);
    fixed_dipole<3>::params fp{{props(), 4.0, 0.0}};
    fp.switch_start = switch_start;
    const hertz<> law({1.2e7, 0.29});
    stepper_t s(stepper_t::dem_type(p, box, law), fixed_dipole<3>(fp), {}, 2e-9);  // ~750 steps in the switch
    const auto energy = [&s, &box] {
      double e = 0;
      for (std::size_t i = 0; i < 2; ++i)
        e += 0.5 * s.particles().mass[i] * s.particles().velocity[i].squaredNorm();
      return e + s.magnetism().energy(s.particles(), box);
    };
    s.step();
    const double before = energy(), u0 = s.magnetism().energy(s.particles(), box);
    while (box.minimum_image(s.particles().position[0], s.particles().position[1]).norm() < 1.1 * rc)
      s.step();
    return std::array<double, 2>{(energy() - before) / std::abs(u0), before};
  };
  const auto sharp = run(1.0), switched = run(0.75);
  MESSAGE("energy change / |U(3 R)|: sharp " << sharp[0] << ", switched " << switched[0]);
  // the sharp cutoff drops U(r_c) ~ U(3 R) (3/4)^3 ~ 0.4 of the start's magnetic energy
  CHECK(std::abs(sharp[0]) > 0.1);
  // with the switch: the Verlet step's O((dt / T)^2) energy error, T ~ 750 steps in the switch: ~1e-6
  CHECK(std::abs(switched[0]) < 1e-4);
}

TEST_CASE("mutual_dipole predictor: the same moments to the tolerance, fewer sweeps with the switch") {
  // 343 spheres on a jittered cubic lattice (20 % volume) moving with fixed random velocities, the
  // moments solved at each of 30 positions 4e-3 R apart; the predictor's moments must agree with
  // the plain warm start's to the solver tolerance (1e-8 relative: a few 1e-8 of the rms moment)
  constexpr int side = 7;
  const double a = std::cbrt(4.0 / 3.0 * 3.14159265358979 * R * R * R / 0.2);
  const periodic_box<3> box(V3::Zero(), V3::Constant(side * a), {true, true, true});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  particle_set<3> p;
  std::vector<V3> v;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        p.add(a * V3(i + 0.5 + 0.2 * u(rng), j + 0.5 + 0.2 * u(rng), k + 0.5 + 0.2 * u(rng)), R, 7000.0);
        v.push_back(4e-3 * R * V3(u(rng), u(rng), u(rng)));
      }
  std::vector<index_pair> pairs;
  cell_list<3>(box, rc + 0.2 * R).find_pairs(p.position, pairs);  // a list with a skin for 30 moves
  const auto run = [&](double switch_start, int order, std::vector<std::vector<V3>>& moments) {
    mutual_dipole<3>::params mp{{props(), 4.0, 0.0}, on_failure::throw_error};
    mp.switch_start = switch_start;
    mp.predictor_order = order;
    mutual_dipole<3> model(mp, gauss_seidel{{1e-8, 200}});
    particle_set<3> q = p;
    long sweeps = 0;
    moments.clear();
    for (int step = 0; step < 30; ++step) {
      for (std::size_t i = 0; i < q.size(); ++i) q.position[i] = box.wrap(q.position[i] + v[i]);
      const auto report = model.update_moments(q, box, pairs);
      if (step >= 5) sweeps += report.iterations;  // past the predictor's start-up
      moments.push_back(q.moment);
    }
    return sweeps;
  };
  std::vector<std::vector<V3>> plain, predicted;
  for (double s : {1.0, 0.75}) {
    const long sweeps_plain = run(s, 0, plain);
    const long sweeps_cubic = run(s, 3, predicted);
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < plain.size(); ++k)
      for (std::size_t i = 0; i < plain[k].size(); ++i) {
        worst = std::max(worst, (plain[k][i] - predicted[k][i]).norm());
        scale = std::max(scale, plain[k][i].norm());
      }
    MESSAGE("switch_start " << s << ": sweeps plain " << sweeps_plain << ", cubic " << sweeps_cubic
                            << ", largest difference / largest moment " << worst / scale);
    CHECK(worst <= 1e-6 * scale);  // both within ~1e-8 of the solution; GS error ~ update / (1 - rho)
    if (s < 1) CHECK(double(sweeps_cubic) <= 0.75 * double(sweeps_plain));  // measured 99 / 232 = 0.43
  }
}

TEST_CASE("mutual_dipole predictor: a checkpoint restarts the warm starts bit for bit") {
  using magnet_t = mutual_dipole<3>;
  using stepper_t =
      coupled_stepper<no_lattice<3>, no_collision, hertz<>, magnet_t, velocity_verlet, no_hydrodynamics>;
  const auto make = [] {
    const periodic_box<3> box(V3::Zero(), V3::Constant(12 * R), {true, true, true});
    particle_set<3> p;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          p.add_with_mass(4 * R * V3(i + 0.5 + 0.1 * u(rng), j + 0.5 + 0.1 * u(rng), k + 0.5 + 0.1 * u(rng)),
                          R, 1e-13, 0.05 * V3(u(rng), u(rng), u(rng)));
    magnet_t::params mp{{props(), 4.0, 0.0}, on_failure::throw_error};
    mp.switch_start = 0.75;
    mp.predictor_order = 3;
    const hertz<> law({1.2e7, 0.29});
    return stepper_t(stepper_t::dem_type(p, box, law), magnet_t(mp, gauss_seidel{{1e-6, 200}}), {}, 2e-8);
  };
  const fs::path path = fs::temp_directory_path() / "mrfluid_predictor_restart.h5ckpt";
  stepper_t whole = make(), first = make();
  for (int k = 0; k < 40; ++k) whole.step(), first.step();
  first.save_checkpoint(path);
  stepper_t restarted = make();
  restarted.load_checkpoint(path);
  for (int k = 0; k < 40; ++k) whole.step(), restarted.step();
  for (std::size_t i = 0; i < whole.particles().size(); ++i) {
    REQUIRE(whole.particles().position[i] == restarted.particles().position[i]);
    REQUIRE(whole.particles().moment[i] == restarted.particles().moment[i]);
  }
  CHECK(whole.magnetism().iterations() == restarted.magnetism().iterations());
  fs::remove(path);
}

TEST_CASE("switch and predictor: bad values are refused, naming the parameter") {
  for (double s : {0.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    fixed_dipole<3>::params fp{{props(), 4.0, 0.0}};
    fp.switch_start = s;
    CHECK_THROWS_WITH_AS(fixed_dipole<3>{fp}, doctest::Contains("fixed_dipole.switch_start"),
                         invalid_parameter);
    mutual_dipole<3>::params mp{{props(), 4.0, 0.0}};
    mp.switch_start = s;
    CHECK_THROWS_WITH_AS(mutual_dipole<3>{mp}, doctest::Contains("mutual_dipole.switch_start"),
                         invalid_parameter);
  }
  for (int k : {-1, 4}) {
    mutual_dipole<3>::params mp{{props(), 4.0, 0.0}};
    mp.predictor_order = k;
    CHECK_THROWS_WITH_AS(mutual_dipole<3>{mp}, doctest::Contains("mutual_dipole.predictor_order"),
                         invalid_parameter);
  }
}
