// lattice_fluid: parameter checks, the run-time stability check, the two streaming schemes agreeing
// to the last bit, and both floating-point types.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <mrfluid/io/checkpoint.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <numbers>

using pull2 = mrfluid::lattice_fluid<mrfluid::D2Q9>;
using aa2 = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, double, mrfluid::aa_pattern>;

namespace {
pull2::params channel() {
  pull2::params p;
  p.extent = {8, 6};
  p.tau = 0.8;
  p.boundary[1].walls = true;
  return p;
}
}  // namespace

TEST_CASE("invalid parameters are rejected, naming the parameter and its value") {
  auto p = channel();
  p.tau = 0.5;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("tau = 0.5"), mrfluid::invalid_parameter);
  p = channel();
  p.tau = 0.3;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("tau = 0.3"), mrfluid::invalid_parameter);
  p = channel();
  p.extent[1] = 0;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("extent.y = 0"), mrfluid::invalid_parameter);
  p = channel();
  p.rho0 = 0;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("rho0 = 0"), mrfluid::invalid_parameter);
  p = channel();
  p.rho0 = -1;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("rho0 = -1"), mrfluid::invalid_parameter);
  p = channel();
  p.boundary[1].upper_velocity = {0.2, 0.0};  // Mach 0.2 sqrt(3) = 0.346 > 0.3
  CHECK_THROWS_WITH_AS(pull2{p},
                       doctest::Contains("boundary.y.upper_velocity (lattice Mach |u_w|/c_s) = 0.346"),
                       mrfluid::invalid_parameter);
  p = channel();
  p.boundary[1].lower_velocity = {0.0, 0.01};
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("boundary.y.lower_velocity.y = 0.01"),
                       mrfluid::invalid_parameter);
  p = channel();
  p.boundary[0].walls = true;
  CHECK_THROWS_WITH_AS(pull2{p}, doctest::Contains("boundary.x.walls"), mrfluid::invalid_parameter);
  p = channel();
  p.boundary[1].upper_velocity = {0.17, 0.0};  // Mach 0.294: accepted
  CHECK_NOTHROW(pull2{p});

  using f3 = mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::bgk, float>;
  f3::params p3;
  p3.extent = {4, 4, 0};
  CHECK_THROWS_WITH_AS(f3{p3}, doctest::Contains("extent.z = 0"), mrfluid::invalid_parameter);
}

TEST_CASE_TEMPLATE("a run that blows up stops with an error naming the step and the node", F, pull2, aa2) {
  typename F::params p;
  p.extent = {32, 32};
  p.tau = 0.5005;  // nu = 1.7e-4: far too little viscosity for this flow
  p.check_interval = 50;
  F f(p);
  const double k = 2 * std::numbers::pi / 32;
  f.initialize([&](const typename F::coordinates& c) {
    const double x = double(c[0]), y = double(c[1]);
    return typename F::state{
        1.0, {-0.35 * std::cos(k * x) * std::sin(k * y), 0.35 * std::sin(k * x) * std::cos(k * y)}};
  });
  bool thrown = false;
  try {
    f.run(20000);
  } catch (const mrfluid::instability_error& e) {
    thrown = true;
    const std::string what = e.what();
    MESSAGE(what);
    CHECK(e.step() % 50 == 0);
    CHECK(what.find("at step " + std::to_string(e.step())) != std::string::npos);
    CHECK(what.find("at node (") != std::string::npos);
    CHECK(what.find("density rho = ") != std::string::npos);
  }
  CHECK(thrown);
}

namespace {
// A stateful collision policy (BGK that poisons one node at one call): exercises the
// CollisionModel contract (ctx.node, f in/out) and the NaN check.
struct poisoning_bgk {
  std::size_t* calls;
  std::size_t node, at_call;
  template <class L, class Real>
  void collide(const mrfluid::collision_context<L, Real>& ctx, mrfluid::population_array<L, Real>& f) {
    mrfluid::bgk{}.collide(ctx, f);
    if (ctx.node == node && ++*calls == at_call) f[0] = std::nan("");
  }
  template <class Real>
  static Real viscosity(Real tau) noexcept {
    return mrfluid::bgk::viscosity(tau);
  }
};
}  // namespace

TEST_CASE("a NaN is caught at the next check, naming the node") {
  using F = mrfluid::lattice_fluid<mrfluid::D2Q9, poisoning_bgk, double, mrfluid::aa_pattern>;
  F::params p;
  p.extent = {8, 8};
  p.tau = 0.9;
  p.check_interval = 10;
  std::size_t calls = 0;
  F f(p, poisoning_bgk{&calls, 3 + 8 * 5, 13});  // node (3, 5) at step 13
  f.run(10);
  CHECK_THROWS_WITH_AS(f.run(10), doctest::Contains("at step 20"), mrfluid::instability_error);
  pull2::params q = channel();
  q.body_force = {std::nan(""), 0.0};
  CHECK_THROWS_WITH_AS(pull2{q}, doctest::Contains("body_force.x = nan"), mrfluid::invalid_parameter);
  CHECK_THROWS_AS(pull2{channel()}.initialize([](const pull2::coordinates&) {
    return pull2::state{std::nan(""), {}};
  }),
                  mrfluid::invalid_parameter);
}

namespace {
// wide: rows of 53 (2D) and 37 (3D) nodes, long enough for the AA streaming step's vector blocks
// (lbm/shifted_window.hpp: 16 floats on AVX-512) with a partial block at either end, and the blocks
// forced on. D2Q9 with BGK takes them; D3Q19 keeps the plain loop (its wide rows check its float bits).
template <class F>
typename F::field run_mixed(std::size_t steps, bool wide = false) {
  typename F::params p;
  using R = decltype(p.tau);  // double or float
  if constexpr (F::D == 2) {
    p.extent = {wide ? std::size_t(53) : std::size_t(7), 9};
  } else {
    p.extent = {wide ? std::size_t(37) : std::size_t(5), 6, 7};
    p.boundary[2].walls = true;
    p.boundary[2].lower_velocity = {0.0, R(0.02), 0.0};
  }
  p.tau = R(0.7);
  if (wide) p.blocks = mrfluid::aa_blocks::always;  // the lattice is far below the automatic threshold
  p.body_force[0] = R(1e-5);
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity[0] = R(0.04);
  F f(p);
  f.initialize([](const typename F::coordinates& c) {
    typename F::state s{};
    s.rho = R(1.0 + 0.001 * double(c[0] % 7 + 2 * c[1]));
    s.u[0] = R(0.01 * double(c[1] % 3) + 0.001 * double(c[0] % 5));
    s.u[1] = R(0);
    return s;
  });
  f.run(steps);
  return f.macroscopic();
}
template <class A, class B>
void check_same(std::size_t steps, bool wide = false) {
  const auto a = run_mixed<A>(steps, wide), b = run_mixed<B>(steps, wide);
  double diff = 0;
  for (std::size_t n = 0; n < a.rho.size(); ++n) {
    diff = std::max(diff, double(std::abs(a.rho[n] - b.rho[n])));
    for (std::size_t c = 0; c < a.u.size(); ++c)
      diff = std::max(diff, double(std::abs(a.u[c][n] - b.u[c][n])));
  }
  CHECK(diff == 0.0);  // same arithmetic on the same values, only the addresses differ
}
}  // namespace

TEST_CASE(
    "two_lattice and aa_pattern agree to the last bit (walls, moving walls, force, odd and even steps)") {
  check_same<pull2, aa2>(37);
  check_same<pull2, aa2>(38);
  using p3 = mrfluid::lattice_fluid<mrfluid::D3Q19>;
  using a3 = mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::bgk, double, mrfluid::aa_pattern>;
  check_same<p3, a3>(21);
  check_same<p3, a3>(22);
}

TEST_CASE_TEMPLATE(
    "two_lattice and aa_pattern agree to the last bit on rows as long as the AA step's vector blocks", Real,
    double, float) {
  using p2 = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, Real>;
  using a2 = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, Real, mrfluid::aa_pattern>;
  check_same<p2, a2>(37, true);
  check_same<p2, a2>(38, true);
  using p3 = mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::bgk, Real>;
  using a3 = mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::bgk, Real, mrfluid::aa_pattern>;
  check_same<p3, a3>(11, true);
  check_same<p3, a3>(12, true);
}

TEST_CASE("wall forces agree between the schemes, also in a duct with walls on y and z") {
  using p3 = mrfluid::lattice_fluid<mrfluid::D3Q19>;
  using a3 = mrfluid::lattice_fluid<mrfluid::D3Q19, mrfluid::bgk, double, mrfluid::aa_pattern>;
  p3::params p;
  p.extent = {4, 6, 5};
  p.tau = 0.9;
  p.boundary[1].walls = true;
  p.boundary[2].walls = true;
  p.boundary[1].upper_velocity = {0.03, 0.0, 0.0};
  for (std::size_t steps : {std::size_t(15), std::size_t(16)}) {
    p3 a(p);
    a3 b(p);
    a.run(steps);
    b.run(steps);
    for (std::size_t axis : {std::size_t(1), std::size_t(2)})
      for (std::size_t side : {std::size_t(0), std::size_t(1)})
        for (std::size_t c = 0; c < 3; ++c)
          CHECK(a.wall_force(axis, side)[c] == doctest::Approx(b.wall_force(axis, side)[c]).epsilon(1e-12));
  }
  p3 a(p);
  CHECK_THROWS_AS((void)a.wall_force(0, 0), mrfluid::invalid_parameter);
}

TEST_CASE("float and double fluids, node count and storage") {
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, float>::params p;
  p.extent = {16, 8};
  p.tau = 0.9f;
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, float> f(p);
  f.run(10);
  CHECK(f.node_count() == 128);
  CHECK(f.steps_done() == 10);
  CHECK(f.total_mass() == doctest::Approx(128.0).epsilon(1e-6));
  // two arrays of 9 x (128 nodes + padding); aa_pattern needs one.
  CHECK(f.population_bytes() >= 2 * 9 * 128 * sizeof(float));
  mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::bgk, float, mrfluid::aa_pattern> g(p);
  CHECK(g.population_bytes() < f.population_bytes());
  static_assert(sizeof(mrfluid::lattice_fluid<mrfluid::D2Q9>) < 1024, "no per-node state in the object");
}

TEST_CASE_TEMPLATE("checkpoint: save, load into a fresh fluid, continue bit for bit", F, pull2, aa2) {
  auto p = channel();
  p.boundary[1].upper_velocity = {0.03, 0.0};
  p.body_force = {1e-5, 0.0};
  F a(p);
  a.run(7);  // odd: the AA fluid is mid-pair
  const auto path = std::filesystem::temp_directory_path() / "mrfluid_lbm_checkpoint_test.chk";
  {
    mrfluid::checkpoint_writer w;
    a.save(w, "fluid.");
    w.write(path);
  }
  F b(p);
  b.load(mrfluid::checkpoint_reader(path), "fluid.");
  CHECK(b.steps_done() == 7);
  a.run(5);
  b.run(5);
  const auto ma = a.macroscopic(), mb = b.macroscopic();
  CHECK(ma.rho == mb.rho);
  CHECK(ma.u[0] == mb.u[0]);
  CHECK(a.wall_force(1, 1)[0] == b.wall_force(1, 1)[0]);

  auto q = p;
  q.extent = {9, 6};
  F c(q);
  CHECK_THROWS_WITH_AS(c.load(mrfluid::checkpoint_reader(path), "fluid."),
                       doctest::Contains("fluid.extent = 8"), mrfluid::invalid_parameter);
  std::filesystem::remove(path);
}
