// Frictional contact laws and their history, unit level: the law on one contact (Coulomb cap,
// the spring carried into a rotated frame, torques), the bad parameters, the critical step with
// the tangential spring, the springs kept across neighbour-list rebuilds and a periodic wrap
// (a sticking contact's force grows as k_t times the displacement throughout), the history's two
// lookups agreeing, and a checkpoint restart bit for bit.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <type_traits>
#include <vector>

#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/io/checkpoint.hpp>

namespace {
using v2 = Eigen::Vector2d;
using v3 = Eigen::Vector3d;
using linear_law = mrfluid::frictional<mrfluid::linear_spring_dashpot<>, mrfluid::linear_tangential<>>;
using rolling_law =
    mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>, mrfluid::elastic_plastic_rolling<>>;

mrfluid::contact_state<3, double> state(double overlap, const v3& n, const v3& vc) {
  return {{overlap, 0.0, 0.5, 1.0}, n, 1.0 - 0.5 * overlap, 1.0 - 0.5 * overlap, vc, v3::Zero()};
}
}  // namespace

TEST_CASE(
    "frictional law: the spring sticks (F_t = -k_t xi), slides at mu F_n, and follows the rotating frame") {
  const linear_law law({{100.0}, {40.0, 0.5}});
  mrfluid::contact_spring<3, double> s;
  // sticking: xi = v_t dt, F_t = -k_t xi (normal force k_n δ = 1, limit 0.5)
  auto r = law.respond(state(0.01, v3(1, 0, 0), v3(3, 0.001, 0)), s, 0.1);
  CHECK(s.tangential.isApprox(v3(0, 1e-4, 0)));
  CHECK(r.force.isApprox(
      v3(-1, -40 * 1e-4, 0)));  // -F_n n + F_t, the normal part from v_c's normal component ignored
  CHECK(r.slip_work == 0);
  // sliding: the trial force 40 * 0.1 = 4 > 0.5: capped, spring reset to what mu F_n holds
  mrfluid::contact_spring<3, double> t;
  r = law.respond(state(0.01, v3(1, 0, 0), v3(0, 1, 0)), t, 0.1);
  CHECK(r.force.y() == doctest::Approx(-0.5));
  CHECK(t.tangential.y() == doctest::Approx(0.5 / 40));
  CHECK(r.slip_work == doctest::Approx(0.5 * (0.1 - 0.5 / 40)));
  // torques: l n × F_t on both bodies (same sign), their sum balances the force's moment
  CHECK(r.torque_i.isApprox(v3(0, 0, (1 - 0.005) * -0.5)));
  CHECK(r.torque_j.isApprox(r.torque_i));
  // the frame rotates by 90 degrees: the old spring, now along the new normal, is turned into the
  // tangent plane with its length kept
  mrfluid::contact_spring<3, double> u;
  u.tangential = v3(0.003, 0.004, 0);
  (void)law.respond(state(0.01, v3(0, 0, 1), v3::Zero()), u, 0.1);
  CHECK(u.tangential.z() == doctest::Approx(0));
  CHECK(u.tangential.norm() == doctest::Approx(0.005));
}

TEST_CASE("frictional law: bad parameters are refused naming the parameter") {
  CHECK_THROWS_WITH_AS(linear_law({{100.0}, {40.0, -0.1}}), doctest::Contains("linear_tangential.friction"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(linear_law({{100.0}, {0.0, 0.3}}), doctest::Contains("linear_tangential.stiffness"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(rolling_law({{1e9, 0.3}, {1e9, 0.6, 0.3}, {0.1}}),
                       doctest::Contains("mindlin_tangential.poisson_ratio"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(rolling_law({{1e9, 0.3}, {1e9, 0.3, 0.3}, {-1.0}}),
                       doctest::Contains("elastic_plastic_rolling.coefficient"), mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS(rolling_law({{1e9, 0.3}, {1e9, 0.3, 0.3, -2.0}, {0.1}}),
                       doctest::Contains("mindlin_tangential.damping_ratio"), mrfluid::invalid_parameter);
}

TEST_CASE("frictional law: the critical step includes the tangential spring on (2/7) m*") {
  const double kn = 100, kt = 80, m = 2;
  const linear_law law({{kn}, {kt, 0.5}});
  const mrfluid::contact_geometry<double> g{0.01, 0, 1, m};
  const double normal = 2 / std::sqrt(kn / m), tangential = 2 / std::sqrt(kt / (2.0 / 7.0 * m));
  CHECK(law.critical_time_step(g) == doctest::Approx(std::min(normal, tangential)));
  CHECK(tangential < normal);
  // Hertz-Mindlin: k_t / S_n = 4 G* / E* = 2 (1 - nu) / (2 - nu) for one material
  const mrfluid::mindlin_tangential<> mindlin({1e9, 0.25, 0.3});
  const mrfluid::hertz<> hertz({1e9, 0.25});
  CHECK(mindlin.stiffness(g) / hertz.stiffness(g) == doctest::Approx(2 * 0.75 / 1.75));
  // dem_system refuses a step between the frictional and the normal-only critical step
  mrfluid::particle_set<2> p;
  p.add_with_mass(v2(1, 1), 0.5, m), p.add_with_mass(v2(2, 1), 0.5, m);
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(4, 4), {false, false});
  mrfluid::dem_system<2, linear_law> friction(p, box, law);
  mrfluid::dem_system<2, mrfluid::linear_spring_dashpot<>> frictionless(p, box, law.normal());
  const double between = 0.5 * (friction.critical_time_step() + frictionless.critical_time_step());
  CHECK(friction.critical_time_step() < frictionless.critical_time_step());
  frictionless.step(between);
  CHECK_THROWS_WITH_AS(friction.step(between), doctest::Contains("critical time step"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("dem_system: a normal-only law carries no friction state") {
  using plain = mrfluid::dem_system<2, mrfluid::hertz<>>;
  static_assert(!plain::frictional_contacts);
  static_assert(std::is_same_v<plain::history_type, mrfluid::no_contact_history>);
  static_assert(mrfluid::dem_system<2, rolling_law>::frictional_contacts);
  static_assert(!mrfluid::FrictionalContactLawIn<mrfluid::hertz<>, 3>);
  static_assert(mrfluid::FrictionalContactLaw<linear_law> && mrfluid::FrictionalContactLaw<rolling_law>);
}

TEST_CASE("contact history: a sticking contact keeps its spring across every rebuild and a periodic wrap") {
  // Two spheres pressed together along y, the upper one sliding along x at a constant speed (both
  // so heavy that the contact forces do not change their velocities), across the periodic x edge.
  // With skin 0 the list is rebuilt every step (the history is searched by key); the tangential
  // force must grow as k_t v t throughout, unbroken by the rebuilds and the wrap.
  const double k = 1e3, kt = 400, v = 1e-3, heavy = 1e18;
  const linear_law law({{k}, {kt, 1e6}});
  const double L = 10, R = 0.5, overlap = 1e-3;
  mrfluid::particle_set<2> p;
  p.add_with_mass(v2(L - 0.02, 1), R, heavy);
  p.add_with_mass(v2(L - 0.02, 1 + 2 * R - overlap), R, heavy, v2(v, 0));
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(L, 4), {true, false});
  mrfluid::dem_system<2, linear_law>::params prm;
  prm.skin_fraction = 0;
  prm.allow_above_critical_time_step = true;  // heavy bodies: the step is not the point here
  mrfluid::dem_system<2, linear_law, mrfluid::velocity_verlet> sys(p, box, law, mrfluid::velocity_verlet{},
                                                                   prm);
  const double dt = 1e-1;
  bool wrapped = false;
  for (int s = 1; s <= 400; ++s) {
    sys.step(dt);
    wrapped = wrapped || sys.particles().position[1].x() < 1;
    const double t = sys.time();
    // the tangential part of the force on the lower sphere: k_t times the distance slid, v t
    // (less a (v t / 2R)^2 / 2 <= 8e-4 share: the normal turns by v t / 2R over the run)
    const v2 n = box.minimum_image(sys.particles().position[0], sys.particles().position[1]).normalized();
    const v2 f = sys.particles().force[0];
    CHECK((f - f.dot(n) * n).norm() == doctest::Approx(kt * v * t).epsilon(1e-3));
    CHECK((f - f.dot(n) * n).x() > 0);  // dragged along +x
  }
  CHECK(wrapped);
  CHECK(sys.neighbours().rebuilds() >= 400);
}

TEST_CASE(
    "contact history: the cursor (same list) and the key search (after a rebuild) find the same springs") {
  mrfluid::contact_history<2> h;
  mrfluid::contact_spring<2, double> s;
  const std::uint64_t a = h.key(0, 1), b = h.key(2, 5), c = h.key(3, 4);
  h.begin_pass(7);
  s.tangential = v2(1, 0), h.records().push_back({a, 2, s});
  s.tangential = v2(2, 0), h.records().push_back({b, 5, s});
  s.tangential = v2(3, 0), h.records().push_back({c, 9, s});
  h.end_pass(0);
  // same list (build 7): slots 2, 5 (not 9: it opened), and a new slot 6
  h.begin_pass(7);
  std::size_t cursor = h.cursor_at(2);
  CHECK((h.find(cursor, 2, a, s) && s.tangential.x() == 1));
  CHECK((h.find(cursor, 5, b, s) && s.tangential.x() == 2));
  CHECK(!h.find(cursor, 6, h.key(1, 2), s));
  CHECK(s.tangential.isZero());
  // a second chunk's cursor, started at its own first slot, finds the same spring
  std::size_t chunk_cursor = h.cursor_at(5);
  CHECK((h.find(chunk_cursor, 5, b, s) && s.tangential.x() == 2));
  h.records().push_back({a, 2, mrfluid::contact_spring<2, double>{v2(10, 0)}});
  h.records().push_back({b, 5, mrfluid::contact_spring<2, double>{v2(20, 0)}});
  h.end_pass(0);
  // rebuilt list (build 8): other slots, found by key
  h.begin_pass(8);
  cursor = h.cursor_at(0);
  CHECK((h.find(cursor, 0, b, s) && s.tangential.x() == 20));
  CHECK((h.find(cursor, 1, a, s) && s.tangential.x() == 10));
  CHECK(!h.find(cursor, 3, c, s));
}

namespace {
// A 2D pile of 24 spheres settling on a floor under gravity (a slow force), frictional contacts
// with rolling resistance: 3000 steps, a checkpoint, 2000 more from the original and from the
// restored copy; `integ` the integrator of both.
template <class Integ>
void check_restart(Integ integ, double step_factor) {
  namespace fs = std::filesystem;
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_friction.ckpt";
  const rolling_law law({{2e5, 0.3, 0.2}, {2e5, 0.3, 0.4, 0.2}, {0.05, 0.1}});
  mrfluid::particle_set<2> p;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 4; ++b) p.add_with_mass(v2(1.1 * a + 0.6 + 0.05 * b, 1.05 * b + 0.55), 0.5, 1.0);
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(7, 8), {true, false});
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1))};
  using sys_t = mrfluid::dem_system<2, rolling_law, Integ>;
  const auto gravity_step = [](sys_t& s, double dt) {
    if (!s.forces_ready()) {
      s.evaluate_initial_contacts();
      for (auto& f : s.particles().force) f.y() -= 9.81;
      s.complete_initial_forces();
    }
    s.advance(dt);
    s.evaluate_contacts();
    for (auto& f : s.particles().force) f.y() -= 9.81;
    s.finish_step(dt);
  };
  sys_t a(p, box, law, law, walls, integ);
  const double dt = step_factor * a.recommended_time_step();
  for (int s = 0; s < 3000; ++s) gravity_step(a, dt);
  REQUIRE(a.contact_springs().pair_contacts().size() > 5);
  {
    mrfluid::checkpoint_writer w;
    a.save(w, "dem.");
    w.write(path);
  }
  sys_t b(p, box, law, law, walls, integ);
  b.load(mrfluid::checkpoint_reader(path), "dem.");
  for (int s = 0; s < 2000; ++s) gravity_step(a, dt), gravity_step(b, dt);
  CHECK(a.particles().position == b.particles().position);
  CHECK(a.particles().omega == b.particles().omega);
  CHECK(a.contact_springs().slip_work() == b.contact_springs().slip_work());
  CHECK(a.contact_springs().slip_work() > 0);
  fs::remove(path);
}
}  // namespace

TEST_CASE("friction: a checkpoint restart continues bit for bit (springs, wall springs, slip work)") {
  check_restart(mrfluid::central_difference{}, 1.0);
}

TEST_CASE("friction with collision sub-stepping: a restart continues bit for bit (held torques, springs)") {
  check_restart(mrfluid::respa<mrfluid::velocity_verlet>(4), 4.0);
}
