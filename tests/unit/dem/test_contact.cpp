// Contact laws, walls, the Verlet list and the contact-force assembly.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <mrfluid/dem/contact/critical_time_step.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/contact_forces.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/verlet_list.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

using v2 = Eigen::Vector2d;
using v3 = Eigen::Vector3d;

TEST_CASE("hertz: Eqs. 2.12-2.13 with the effective radius and modulus") {
  const mrfluid::hertz<>::params a{.youngs_modulus = 2e9, .poisson_ratio = 0.25};
  const mrfluid::hertz<>::params b{.youngs_modulus = 5e9, .poisson_ratio = 0.4};
  const mrfluid::hertz<> law(a, b);
  const double Es = 1.0 / ((1 - 0.25 * 0.25) / 2e9 + (1 - 0.4 * 0.4) / 5e9);
  CHECK(law.effective_modulus() == doctest::Approx(Es).epsilon(1e-14));
  const double R1 = 1e-3, R2 = 3e-3, Rs = R1 * R2 / (R1 + R2), d = 1e-5;
  CHECK(law.penalty_coefficient(Rs) == doctest::Approx(4.0 / 3.0 * Es * std::sqrt(Rs)).epsilon(1e-14));
  const mrfluid::contact_geometry<double> g{d, 0.3, Rs, 1e-6};
  CHECK(law.normal_force(g) ==
        doctest::Approx(4.0 / 3.0 * Es * std::sqrt(Rs) * std::pow(d, 1.5)).epsilon(1e-13));
  CHECK(law.elastic_energy(g) ==
        doctest::Approx(0.4 * law.penalty_coefficient(Rs) * std::pow(d, 2.5)).epsilon(1e-13));
  CHECK(law.stiffness(g) == doctest::Approx(1.5 * law.penalty_coefficient(Rs) * std::sqrt(d)).epsilon(1e-13));
  CHECK(law.damping(g) == 0.0);
  // same material: E* = E / (2 (1 - ν²)); a rigid wall: E* = E / (1 - ν²)
  CHECK(mrfluid::hertz<>(a).effective_modulus() == doctest::Approx(2e9 / (2 * (1 - 0.0625))));
  const mrfluid::hertz<> wall(a, {.youngs_modulus = INFINITY, .poisson_ratio = 0.3});
  CHECK(wall.effective_modulus() == doctest::Approx(2e9 / (1 - 0.0625)));
  // the Johnson impact formulas agree with each other: t_c = 2.86827 (m*² / (R* E*² v0))^{1/5}
  const double v0 = 0.7, ms = 2e-6;
  CHECK(law.contact_time(v0, Rs, ms) ==
        doctest::Approx(2.86827 * std::pow(ms * ms / (Rs * Es * Es * v0), 0.2)).epsilon(1e-5));
}

TEST_CASE("hertz: optional Tsuji damping c = 2 sqrt(5/6) ζ sqrt(m* S_n)") {
  const double zeta = mrfluid::hertz<>::damping_ratio_for_restitution(0.5);
  CHECK(zeta == doctest::Approx(-std::log(0.5) / std::sqrt(M_PI * M_PI + std::log(0.5) * std::log(0.5))));
  const mrfluid::hertz<> law({.youngs_modulus = 1e8, .poisson_ratio = 0.3, .damping_ratio = zeta});
  const mrfluid::contact_geometry<double> g{1e-5, 0.2, 5e-4, 3e-6};
  const double Sn = 2 * law.effective_modulus() * std::sqrt(5e-4 * 1e-5);
  const double c = 2 * std::sqrt(5.0 / 6.0) * zeta * std::sqrt(3e-6 * Sn);
  CHECK(law.damping(g) == doctest::Approx(c).epsilon(1e-12));
  const mrfluid::hertz<> elastic({.youngs_modulus = 1e8, .poisson_ratio = 0.3});
  CHECK(law.normal_force(g) == doctest::Approx(elastic.normal_force(g) + c * 0.2).epsilon(1e-12));
}

TEST_CASE("critical time step: Eq. 2.10, the damped bound and the polydisperse bound") {
  CHECK(mrfluid::critical_time_step(4.0, 1.0) == doctest::Approx(1.0));  // 2/ω, ω = 2
  // ζ = 0.5: (2/ω)(sqrt(1.25) - 0.5)
  CHECK(mrfluid::critical_time_step(4.0, 1.0, 2.0) == doctest::Approx(std::sqrt(1.25) - 0.5));
  const mrfluid::linear_spring_dashpot<> lin({.stiffness = 8.0});
  mrfluid::particle_set<2> p;
  p.add_with_mass(v2(0, 0), 1.0, 2.0);
  p.add_with_mass(v2(3, 0), 2.0, 6.0);
  // pairs: m* >= m_min / 2 = 1; walls: m* = m_min = 2
  CHECK(mrfluid::critical_time_step(lin, &lin, p, 0.01) == doctest::Approx(2.0 / std::sqrt(8.0 / 1.0)));
  const mrfluid::hertz<> h({.youngs_modulus = 1e6, .poisson_ratio = 0.3});
  const double dt = mrfluid::critical_time_step(h, static_cast<const mrfluid::hertz<>*>(nullptr), p, 0.02);
  const double Sn = 2 * h.effective_modulus() * std::sqrt(1.0 * 0.02);  // R* <= R_max / 2 = 1
  CHECK(dt == doctest::Approx(2.0 / std::sqrt(Sn / 1.0)));
  CHECK_NOTHROW(mrfluid::check_time_step(0.5, 1.0));
  CHECK_THROWS_WITH_AS(mrfluid::check_time_step(1.5, 1.0), doctest::Contains("dt = 1.5"),
                       mrfluid::invalid_parameter);
  CHECK_NOTHROW(mrfluid::check_time_step(1.5, 1.0, true));
  CHECK_THROWS_AS(mrfluid::check_time_step(-1.0, 1.0, true), mrfluid::invalid_parameter);
}

TEST_CASE("contact forces: Newton's third law to round-off on a random 3D packing") {
  const mrfluid::periodic_box<3> box(v3(0, 0, 0), v3(12, 12, 12), {true, true, false});
  mrfluid::particle_set<3> p;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 12), r(0.4, 0.6), w(-1, 1);
  for (int k = 0; k < 800; ++k)
    p.add_with_mass(v3(u(rng), u(rng), u(rng)), r(rng), 1.0, v3(w(rng), w(rng), w(rng)));
  const mrfluid::hertz<> law({.youngs_modulus = 1e5, .poisson_ratio = 0.3, .damping_ratio = 0.2});
  mrfluid::cell_list<3> cells(box, 1.2);
  const auto pairs = cells.find_pairs(p.position);
  mrfluid::contact_statistics<double> stats;
  mrfluid::accumulate_contact_forces(std::span<const mrfluid::index_pair>(pairs), p, box, law, 0.6, stats);
  REQUIRE(stats.contacts > 100);
  v3 total = v3::Zero();
  double scale = 0;
  for (const auto& f : p.force) total += f, scale += f.norm();
  CHECK(total.norm() <= 1e-13 * scale);  // only the round-off of summing ~N forces
  // per contact the two contributions are exact negatives: one pair alone
  mrfluid::particle_set<3> q;
  q.add_with_mass(v3(1, 1, 1), 0.5, 1.0, v3(0.3, 0, 0));
  q.add_with_mass(v3(1.9, 1.2, 1.1), 0.5, 2.0, v3(-0.2, 0.1, 0));
  const std::vector<mrfluid::index_pair> one{{0, 1}};
  mrfluid::contact_statistics<double> s1;
  mrfluid::accumulate_contact_forces(std::span<const mrfluid::index_pair>(one), q, box, law, 0.5, s1);
  CHECK(s1.contacts == 1);
  CHECK(q.force[0] == -q.force[1]);
  CHECK(q.force[0].dot(v3(0.9, 0.2, 0.1)) < 0);  // repulsive: pushes 0 away from 1
}

TEST_CASE("walls: same law with R* = R, m* = m; the wall receives the opposite force") {
  mrfluid::particle_set<2> p;
  p.add_with_mass(v2(1.0, 0.49), 0.5, 2.0, v2(0.0, -0.1));  // δ = 0.01 against the bottom
  p.add_with_mass(v2(3.0, 1.98), 0.5, 2.0);                 // δ = 0.02 against the top
  p.add_with_mass(v2(5.0, 1.0), 0.5, 2.0);                  // free
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 3)),
                                           mrfluid::flat_wall<2>::make(v2(0, 2.46), v2(0, -1), v2(0.7, 0))};
  const mrfluid::linear_spring_dashpot<> law({.stiffness = 100.0, .restitution = 0.5});
  mrfluid::contact_statistics<double> stats;
  mrfluid::accumulate_wall_forces(std::span<mrfluid::flat_wall<2>>(walls), p, law, stats);
  CHECK(stats.contacts == 2);
  const double c = law.damping({0.01, 0, 0.5, 2.0});
  CHECK(p.force[0].y() == doctest::Approx(100.0 * 0.01 + c * 0.1));
  CHECK(p.force[1].y() == doctest::Approx(-100.0 * 0.02));  // tangential wall motion: no normal rate
  CHECK(p.force[2].norm() == 0.0);
  CHECK(walls[0].force.y() == doctest::Approx(-p.force[0].y()));
  CHECK(walls[1].force.y() == doctest::Approx(-p.force[1].y()));
  CHECK(stats.max_overlap_ratio == doctest::Approx(0.04));
  mrfluid::advance_walls(std::span<mrfluid::flat_wall<2>>(walls), 2.0);
  CHECK(walls[1].point.x() == doctest::Approx(1.4));
  CHECK_THROWS_AS(mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 0)), mrfluid::invalid_parameter);
}

TEST_CASE("verlet list: every pair within the cutoff is listed while particles move; rebuilds are rare") {
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(40, 30), {true, true});
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1), w(-1, 1);
  std::vector<v2> x, v;
  for (int k = 0; k < 300; ++k) x.emplace_back(40 * u(rng), 30 * u(rng)), v.emplace_back(w(rng), w(rng));
  const double cutoff = 2.0, skin = 0.4, dt = 0.01;
  mrfluid::verlet_list<2> list(box, cutoff, skin);
  int steps = 0;
  for (; steps < 500; ++steps) {
    list.update(x);
    auto listed = list.pairs();
    std::sort(listed.begin(), listed.end());
    for (const auto& pr : mrfluid::brute_force_pairs<2, double>(box, x, cutoff)) {
      REQUIRE(std::binary_search(listed.begin(), listed.end(), pr));
    }
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = box.wrap(x[k] + dt * v[k]);
  }
  // |v| <= sqrt(2): half the skin (0.2) takes >= 14 steps
  MESSAGE("rebuilds: " << list.rebuilds() << " in " << steps << " steps");
  CHECK(list.rebuilds() < steps / 10);
  CHECK(list.rebuilds() > 1);
  CHECK_THROWS_AS(mrfluid::verlet_list<2>(box, 14.0, 2.0), mrfluid::invalid_parameter);  // > L_y / 2
}

TEST_CASE("dem_system: float, 3D, walls, both integrators compile and step") {
  using v3f = Eigen::Vector3f;
  mrfluid::particle_set<3, float> p;
  p.add_with_mass(v3f(1, 1, 1), 0.5f, 1.0f, v3f(0.1f, 0, 0));
  p.add_with_mass(v3f(2.005f, 1, 1), 0.5f, 1.0f);
  const mrfluid::periodic_box<3, float> box(v3f(0, 0, 0), v3f(5, 5, 5), {true, true, false});
  std::vector<mrfluid::flat_wall<3, float>> walls{
      mrfluid::flat_wall<3, float>::make(v3f(0, 0, 0), v3f(0, 0, 1))};
  const mrfluid::hertz<float> law({.youngs_modulus = 1e4f, .poisson_ratio = 0.3f});
  mrfluid::dem_system<3, mrfluid::hertz<float>, mrfluid::velocity_verlet> a(p, box, law, law, walls);
  mrfluid::dem_system<3, mrfluid::hertz<float>, mrfluid::central_difference> b(p, box, law, law, walls);
  for (int s = 0; s < 10; ++s) a.step(a.recommended_time_step()), b.step(b.recommended_time_step());
  CHECK(a.particles().position[0].allFinite());
  CHECK(b.particles().position[0].allFinite());
}
