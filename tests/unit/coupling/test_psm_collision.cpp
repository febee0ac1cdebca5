#include <doctest/doctest.h>

#include <mrfluid/coupling/hydrodynamic_force.hpp>
#include <mrfluid/coupling/solid_fraction.hpp>
#include <mrfluid/dem/particles.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/macroscopic.hpp>
#include <mrfluid/lbm/psm.hpp>
#include <mrfluid/lbm/trt.hpp>
#include <random>

namespace {
using vec2 = Eigen::Vector2d;
using vec3 = Eigen::Vector3d;
namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

template <class L>
using pop = mrfluid::population_array<L, double>;
template <class L>
using vel = std::array<double, static_cast<std::size_t>(L::d)>;

// Random populations near equilibrium (rho ~ 1, |u| ~ 0.05) and the context the solver would build.
template <class L>
mrfluid::collision_context<L, double> make_context(std::mt19937_64& gen, pop<L>& f, std::size_t node,
                                                   double tau, bool with_force) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vel<L> u0{};
  for (auto& a : u0) a = 0.05 * u(gen);
  f = mrfluid::equilibria<L, double>(1.0 + 0.02 * u(gen), u0);
  for (auto& fi : f) fi *= 1.0 + 0.05 * u(gen);  // a non-equilibrium part
  mrfluid::collision_context<L, double> ctx{};
  ctx.node = node;
  ctx.omega = 1.0 / tau;
  vel<L> j{};
  mrfluid::moments<L, double>(f, ctx.rho, j);
  if (with_force) {
    for (auto& a : ctx.force) a = 1e-3 * u(gen);
  }
  ctx.u = mrfluid::guo_velocity<static_cast<std::size_t>(L::d), double>(j, ctx.rho, ctx.force);
  return ctx;
}

// The context the solver builds when stepped with the coverage as node field: the node's cell view.
template <class L, int D>
auto with_cell(const mrfluid::collision_context<L, double>& ctx, mrfluid::solid_coverage<D>& cov) {
  using cell = typename mrfluid::solid_coverage<D>::cell_view;
  return mrfluid::collision_context<L, double, cell>{ctx.node,  ctx.rho,   ctx.u,
                                                     ctx.force, ctx.omega, cov.cell(ctx.node)};
}

template <class L>
vel<L> momentum(const pop<L>& f) {
  double rho = 0;
  vel<L> j{};
  mrfluid::moments<L, double>(f, rho, j);
  return j;
}

template <class L>
double mass(const pop<L>& f) {
  double s = 0;
  for (const double fi : f) s += fi;
  return s;
}

// Two discs in contact (overlapping by 0.5) and one alone, moving and spinning, on a 24 x 24 lattice.
mrfluid::solid_coverage<2> two_touching_discs() {
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{24, 24}, {true, true}});
  cov.build(std::vector<vec2>{vec2(8.3, 12.1), vec2(13.6, 12.4), vec2(4.0, 4.0)},
            std::vector<double>{2.9, 2.9, 1.3},
            std::vector<vec2>{vec2(0.02, -0.01), vec2(-0.03, 0.01), vec2(0.0, 0.04)},
            std::vector<double>{0.004, -0.006, 0.01});
  return cov;
}
}  // namespace

TEST_CASE("psm: weightings at the limits and the seed's formula") {
  CHECK(W::noble_torczynski::weight(0.0, 0.8) == 0.0);
  CHECK(W::noble_torczynski::weight(1.0, 0.8) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(W::noble_torczynski::weight(0.5, 1.0) == doctest::Approx(0.5 * 0.5 / (0.5 + 0.5)).epsilon(1e-15));
  CHECK(W::noble_torczynski::weight(0.3, 0.75) == doctest::Approx(0.3 * 0.25 / (0.7 + 0.25)).epsilon(1e-15));
  CHECK(W::solid_fraction::weight(0.3, 0.75) == 0.3);
  static_assert(mrfluid::CollisionModel<mrfluid::psm<>, mrfluid::D2Q9, double>);
  static_assert(mrfluid::CollisionModel<mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::holdych>,
                                        mrfluid::D3Q19, double>);
  static_assert(
      mrfluid::CollisionModelFor<mrfluid::psm<>, mrfluid::D2Q9, double, mrfluid::solid_coverage<2>>);
}

TEST_CASE("psm: an uncovered node and a node without cell data (no field) are exactly BGK") {
  std::mt19937_64 gen(1);
  auto cov = two_touching_discs();
  const mrfluid::psm<> bound;
  const mrfluid::psm<> unbound;
  for (const std::size_t node : {std::size_t(0), std::size_t(23 + 24 * 23)}) {
    pop<mrfluid::D2Q9> f;
    const auto ctx = make_context<mrfluid::D2Q9>(gen, f, node, 0.8, true);
    REQUIRE(cov.head(node) == cov.none);
    auto a = f, b = f, c = f;
    mrfluid::bgk{}.collide(ctx, a);
    bound.collide(with_cell(ctx, cov), b);
    unbound.collide(ctx, c);
    CHECK(a == b);
    CHECK(a == c);
  }
}

TEST_CASE_TEMPLATE("psm: mass is conserved and fluid + particle momentum balances the body force", P,
                   mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>,
                   mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::holdych>,
                   mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::superposition>,
                   mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::noble_torczynski>,
                   mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::holdych>,
                   mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::superposition>,
                   mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::noble_torczynski>,
                   mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::superposition>) {
  std::mt19937_64 gen(2);
  auto cov = two_touching_discs();
  const P policy;
  double worst_mass = 0, worst_mom = 0;
  int shared = 0, nodes = 0;
  for (const double tau : {0.6, 0.75, 1.0, 1.5}) {
    for (std::size_t node = 0; node < cov.extent().nodes(); ++node) {
      const auto h = cov.head(node);
      if (h == cov.none) continue;
      ++nodes;
      if (cov.entries()[static_cast<std::size_t>(h)].next != cov.none) ++shared;
      pop<mrfluid::D2Q9> f;
      const auto ctx = make_context<mrfluid::D2Q9>(gen, f, node, tau, true);
      const double g = cov.gamma(node);
      const double b = P::weighting::weight(g, tau);
      auto post = f;
      policy.collide(with_cell(ctx, cov), post);
      worst_mass = std::max(worst_mass, std::abs(mass<mrfluid::D2Q9>(post) - mass<mrfluid::D2Q9>(f)));
      // Fluid momentum change + force on the particles = the body force weighted by (1 - B).
      const auto j0 = momentum<mrfluid::D2Q9>(f), j1 = momentum<mrfluid::D2Q9>(post);
      vec2 on_particles = vec2::Zero();
      for (auto e = h; e != cov.none; e = cov.entries()[static_cast<std::size_t>(e)].next) {
        on_particles += cov.entries()[static_cast<std::size_t>(e)].force;
      }
      for (int a = 0; a < 2; ++a) {
        const auto aa = static_cast<std::size_t>(a);
        worst_mom =
            std::max(worst_mom, std::abs(j1[aa] - j0[aa] + on_particles[a] - (1 - b) * ctx.force[aa]));
      }
    }
  }
  CHECK(nodes > 50);
  CHECK(shared > 0);
  CHECK(worst_mass < 1e-15);  // sums of O(1) populations: a few ulps
  CHECK(worst_mom < 1e-15);
}

TEST_CASE("psm: a fully covered node relaxes to the solid velocity (seed and Holdych operators)") {
  std::mt19937_64 gen(4);
  // A disc much larger than a cell: its interior cells are covered entirely (gamma = 1, B = 1).
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{20, 20}, {true, true}});
  const vec2 v(0.03, -0.02);
  cov.build(std::vector<vec2>{vec2(10.0, 10.0)}, std::vector<double>{5.0}, std::vector<vec2>{v},
            std::vector<double>{0.0});
  const std::size_t node = 10 + 20 * 10;
  REQUIRE(cov.gamma(node) == 1.0);
  pop<mrfluid::D2Q9> f;
  const auto ctx = make_context<mrfluid::D2Q9>(gen, f, node, 0.9, false);
  auto a = f, b = f, c = f;
  mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>().collide(with_cell(ctx, cov), a);
  mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::holdych>().collide(with_cell(ctx, cov), b);
  mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::superposition>().collide(with_cell(ctx, cov), c);
  const auto ja = momentum<mrfluid::D2Q9>(a), jb = momentum<mrfluid::D2Q9>(b),
             jc = momentum<mrfluid::D2Q9>(c);
  const auto j0 = momentum<mrfluid::D2Q9>(f);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    CHECK(ja[k] == doctest::Approx(ctx.rho * v[kk]).epsilon(1e-14));
    CHECK(jb[k] == doctest::Approx(ctx.rho * v[kk]).epsilon(1e-14));
    // Superposition reflects the momentum about the solid velocity: j* = 2 rho u_s - j.
    CHECK(jc[k] == doctest::Approx(2 * ctx.rho * v[kk] - j0[k]).epsilon(1e-14));
  }
}

TEST_CASE("psm: under a body force a fully covered node still leaves with the solid's momentum") {
  // lbm/psm.hpp, "Body force and the solid operator": the solid operators see u_B = u - B F/(2 rho),
  // so at B = 1 the post-collision momentum is rho u_s, whatever the force (before: rho u_s + F/2
  // for the seed's operator, a flow through the particle). Both fluid collisions, both operators
  // that use the fluid velocity.
  std::mt19937_64 gen(7);
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{20, 20}, {true, true}});
  const vec2 v(0.03, -0.02);
  cov.build(std::vector<vec2>{vec2(10.0, 10.0)}, std::vector<double>{5.0}, std::vector<vec2>{v},
            std::vector<double>{0.0});
  const std::size_t node = 10 + 20 * 10;
  REQUIRE(cov.gamma(node) == 1.0);
  for (const double tau : {0.6, 0.9, 3.0}) {
    pop<mrfluid::D2Q9> f;
    auto ctx = make_context<mrfluid::D2Q9>(gen, f, node, tau, true);
    for (auto& a : ctx.force) a *= 10.0;  // |F| ~ 1e-2, far above round-off; u follows F
    ctx.u = mrfluid::guo_velocity<2, double>(momentum<mrfluid::D2Q9>(f), ctx.rho, ctx.force);
    auto a = f, b = f, c = f;
    mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>().collide(with_cell(ctx, cov), a);
    mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::holdych>().collide(with_cell(ctx, cov), b);
    mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::noble_torczynski>().collide(with_cell(ctx, cov), c);
    for (const auto* post : {&a, &b, &c}) {
      const auto j = momentum<mrfluid::D2Q9>(*post);
      for (std::size_t k = 0; k < 2; ++k) {
        // Round-off of sums of O(0.4) populations: ~1e-16, against F/2 ~ 5e-3 before the fix.
        CHECK(std::abs(j[k] - ctx.rho * v[static_cast<Eigen::Index>(k)]) < 1e-15);
      }
    }
  }
}

TEST_CASE("psm: particles sharing a cell each get their share of the force") {
  std::mt19937_64 gen(5);
  // Two discs overlapping by 1 with the same velocity: in a shared cell the forces split as the
  // (capped) fractions.
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{24, 24}, {true, true}});
  const vec2 v(0.01, 0.0);
  cov.build(std::vector<vec2>{vec2(9.0, 12.3), vec2(14.0, 12.3)}, std::vector<double>{3.0, 3.0},
            std::vector<vec2>{v, v}, std::vector<double>{0.0, 0.0});
  const mrfluid::psm<> policy;
  int checked = 0;
  for (std::size_t node = 0; node < cov.extent().nodes(); ++node) {
    const auto h = cov.head(node);
    if (h == cov.none) continue;
    const auto& e1 = cov.entries()[static_cast<std::size_t>(h)];
    if (e1.next == cov.none) continue;
    const auto& e2 = cov.entries()[static_cast<std::size_t>(e1.next)];
    pop<mrfluid::D2Q9> f;
    const auto ctx = make_context<mrfluid::D2Q9>(gen, f, node, 0.75, false);
    policy.collide(with_cell(ctx, cov), f);
    CHECK(e1.force[0] * e2.gamma == doctest::Approx(e2.force[0] * e1.gamma).epsilon(1e-12));
    CHECK(e1.force[1] * e2.gamma == doctest::Approx(e2.force[1] * e1.gamma).epsilon(1e-12));
    ++checked;
  }
  CHECK(checked > 0);
}

TEST_CASE("psm: D3Q19 node conserves mass and balances momentum") {
  std::mt19937_64 gen(6);
  mrfluid::solid_coverage<3> cov(mrfluid::lattice_extent<3>{{12, 12, 12}, {true, true, true}});
  cov.build(std::vector<vec3>{vec3(6.2, 5.9, 6.4)}, std::vector<double>{2.6},
            std::vector<vec3>{vec3(0.01, 0.02, -0.01)}, std::vector<vec3>{vec3(0.001, -0.002, 0.003)});
  const mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski> policy;
  double worst = 0;
  for (std::size_t node = 0; node < cov.extent().nodes(); ++node) {
    const auto h = cov.head(node);
    if (h == cov.none) continue;
    pop<mrfluid::D3Q19> f;
    const auto ctx = make_context<mrfluid::D3Q19>(gen, f, node, 0.7, true);
    auto post = f;
    policy.collide(with_cell(ctx, cov), post);
    const double b = W::noble_torczynski::weight(cov.gamma(node), 0.7);
    const auto j0 = momentum<mrfluid::D3Q19>(f), j1 = momentum<mrfluid::D3Q19>(post);
    const auto& e = cov.entries()[static_cast<std::size_t>(h)];
    worst = std::max(worst, std::abs(mass<mrfluid::D3Q19>(post) - mass<mrfluid::D3Q19>(f)));
    for (std::size_t a = 0; a < 3; ++a) {
      worst = std::max(
          worst, std::abs(j1[a] - j0[a] + e.force[static_cast<Eigen::Index>(a)] - (1 - b) * ctx.force[a]));
    }
  }
  CHECK(worst < 2e-15);
}

TEST_CASE("hydrodynamic loads: force and torque sums per particle, and the quasi-3D 2R factor") {
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{16, 16}, {true, true}});
  cov.build(std::vector<vec2>{vec2(8.0, 8.0)}, std::vector<double>{2.0}, std::vector<vec2>{vec2::Zero()},
            std::vector<double>{0.0});
  // Put a known force on every entry: a uniform +x force gives no torque about the centre (the
  // covered cells are symmetric about y = 8); a force proportional to (-ry, rx) gives torque sum |r|^2.
  double expected_torque = 0;
  for (auto& e : cov.entries()) {
    e.force = vec2(1.0, 0.0) + 0.1 * vec2(-e.offset[1], e.offset[0]);
    expected_torque += 0.1 * e.offset.squaredNorm();
  }
  const auto loads = mrfluid::sum_hydrodynamic_loads(cov, 1);
  CHECK(loads.force[0][0] == doctest::Approx(double(cov.entries().size())).epsilon(1e-14));
  CHECK(loads.force[0][1] == doctest::Approx(0.0).scale(1.0).epsilon(1e-12));
  CHECK(loads.torque[0] == doctest::Approx(expected_torque).epsilon(1e-13));
  // To SI with the seed's units: force per depth times 2R.
  const mrfluid::unit_converter u(0.5e-6, 0.75, 1e-4, 1000.0);
  const mrfluid::coupling_units<2> cu(u);
  mrfluid::particle_set<2> ps;
  ps.add(vec2(4e-6, 4e-6), 1.0e-6, 7000.0);  // R = 2 h
  mrfluid::add_hydrodynamic_loads(loads, cu, ps);
  CHECK(ps.force[0][0] ==
        doctest::Approx(u.force_per_length_to_physical(loads.force[0][0]) * 2e-6).epsilon(1e-13));
  CHECK(ps.torque[0] ==
        doctest::Approx(u.torque_to_physical(loads.torque[0]) / 0.5e-6 * 2e-6).epsilon(1e-13));
}

TEST_CASE("hydrodynamic loads in 3D: torque r x F and the SI conversion without the 2R factor") {
  mrfluid::solid_coverage<3> cov(mrfluid::lattice_extent<3>{{12, 12, 12}, {true, true, true}});
  cov.build(std::vector<vec3>{vec3(6.0, 6.0, 6.0)}, std::vector<double>{2.2}, std::vector<vec3>{vec3::Zero()},
            std::vector<vec3>{vec3::Zero()});
  vec3 expected_torque = vec3::Zero(), expected_force = vec3::Zero();
  for (auto& e : cov.entries()) {
    e.force = vec3(0.3, -0.1, 0.2) + 0.05 * vec3(0.0, 0.0, 1.0).cross(e.offset);
    expected_force += e.force;
    expected_torque += e.offset.cross(e.force);
  }
  const auto loads = mrfluid::sum_hydrodynamic_loads(cov, 1);
  CHECK((loads.force[0] - expected_force).norm() < 1e-12);
  CHECK((loads.torque[0] - expected_torque).norm() < 1e-12);
  CHECK(loads.torque[0][2] > 0);  // the swirl about z gives a positive z torque
  const mrfluid::unit_converter u(0.5e-6, 0.75, 1e-4, 1000.0);
  const mrfluid::coupling_units<3> cu(u);
  mrfluid::particle_set<3> ps;
  ps.add(vec3(3e-6, 3e-6, 3e-6), 1.1e-6, 7000.0);
  mrfluid::add_hydrodynamic_loads(loads, cu, ps);
  for (int a = 0; a < 3; ++a) {
    CHECK(ps.force[0][a] == doctest::Approx(u.force_to_physical(loads.force[0][a])).epsilon(1e-13));
    CHECK(ps.torque[0][a] == doctest::Approx(u.torque_to_physical(loads.torque[0][a])).epsilon(1e-13));
  }
}
