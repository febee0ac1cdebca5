// mrfluid::trt at one node: BGK as a special case, conservation, the weighted hook (psm's fluid
// part), parameters and the viscosity the fluid reports.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/fluid.hpp>
#include <mrfluid/lbm/macroscopic.hpp>
#include <mrfluid/lbm/trt.hpp>
#include <random>
#include <type_traits>

namespace {
template <class L>
using pop = mrfluid::population_array<L, double>;
template <class L>
using vel = std::array<double, static_cast<std::size_t>(L::d)>;

// Random populations near equilibrium (rho ~ 1, |u| ~ 0.05, 5 % non-equilibrium) and their context.
template <class L>
mrfluid::collision_context<L, double> make_context(std::mt19937_64& gen, pop<L>& f, double tau, bool forced) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vel<L> u0{};
  for (auto& a : u0) a = 0.05 * u(gen);
  f = mrfluid::equilibria<L, double>(1.0 + 0.02 * u(gen), u0);
  for (auto& fi : f) fi *= 1.0 + 0.05 * u(gen);
  mrfluid::collision_context<L, double> ctx{};
  ctx.omega = 1.0 / tau;
  vel<L> j{};
  mrfluid::moments<L, double>(f, ctx.rho, j);
  if (forced) {
    for (auto& a : ctx.force) a = 1e-3 * u(gen);
  }
  ctx.u = mrfluid::guo_velocity<static_cast<std::size_t>(L::d), double>(j, ctx.rho, ctx.force);
  return ctx;
}

template <class L>
double max_diff(const pop<L>& a, const pop<L>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

template <class L>
void check_bgk_limit() {
  std::mt19937_64 gen(11);
  double worst = 0;
  for (const double tau : {0.55, 0.8, 1.0, 2.5}) {
    const mrfluid::trt t((tau - 0.5) * (tau - 0.5));  // tau- = tau+: one relaxation rate
    for (const bool forced : {false, true}) {
      for (int k = 0; k < 50; ++k) {
        pop<L> f;
        const auto ctx = make_context<L>(gen, f, tau, forced);
        auto a = f, b = f;
        mrfluid::bgk{}.collide(ctx, a);
        t.collide(ctx, b);
        worst = std::max(worst, max_diff<L>(a, b));
      }
    }
  }
  // Populations O(0.4) and the same algebra regrouped (f+-, the pair sums): a few ulps.
  CHECK(worst < 1e-15);
}

template <class L>
void check_conservation() {
  std::mt19937_64 gen(12);
  double worst_mass = 0, worst_mom = 0;
  for (const double tau : {0.51, 0.7, 1.0, 5.0}) {
    for (const double magic : {3.0 / 16.0, 0.25, 1.0 / 12.0}) {
      const mrfluid::trt t(magic);
      pop<L> f;
      const auto ctx = make_context<L>(gen, f, tau, true);
      double rho0 = 0, rho1 = 0;
      vel<L> j0{}, j1{};
      mrfluid::moments<L, double>(f, rho0, j0);
      t.collide(ctx, f);
      mrfluid::moments<L, double>(f, rho1, j1);
      worst_mass = std::max(worst_mass, std::abs(rho1 - rho0));
      for (std::size_t a = 0; a < j0.size(); ++a)
        worst_mom = std::max(worst_mom, std::abs(j1[a] - j0[a] - ctx.force[a]));
    }
  }
  CHECK(worst_mass < 1e-15);  // sums of O(1) populations: a few ulps
  CHECK(worst_mom < 1e-15);
}

// The weighted hook at weight 1 is the collision itself; at weight w it is w times the change.
template <class L, class C>
void check_weighted_hook(const C& c) {
  std::mt19937_64 gen(13);
  double worst = 0;
  for (const double tau : {0.6, 1.0, 3.0}) {
    for (const double w : {1.0, 0.37}) {
      pop<L> f;
      auto ctx = make_context<L>(gen, f, tau, true);
      const auto feq = mrfluid::equilibria<L, double>(ctx.rho, ctx.u);
      pop<L> relax{}, source{};
      c.weighted_collision(ctx, f, feq, w, relax, source, std::true_type{});
      auto full = f;
      c.collide(ctx, full);
      for (std::size_t i = 0; i < f.size(); ++i)
        worst = std::max(worst, std::abs(relax[i] + source[i] - w * (full[i] - f[i])));
    }
  }
  CHECK(worst < 1e-15);
}
}  // namespace

TEST_CASE("TRT with Lambda = (tau - 1/2)^2 is BGK to round-off") {
  check_bgk_limit<mrfluid::D2Q9>();
  check_bgk_limit<mrfluid::D3Q19>();
}

TEST_CASE("TRT conserves mass and adds exactly F to the momentum") {
  check_conservation<mrfluid::D2Q9>();
  check_conservation<mrfluid::D3Q19>();
}

TEST_CASE("weighted hook (psm's fluid part) of bgk and trt: weight x the collision's change") {
  check_weighted_hook<mrfluid::D2Q9>(mrfluid::bgk{});
  check_weighted_hook<mrfluid::D3Q19>(mrfluid::bgk{});
  check_weighted_hook<mrfluid::D2Q9>(mrfluid::trt{});
  check_weighted_hook<mrfluid::D3Q19>(mrfluid::trt(0.25));
}

TEST_CASE("TRT prepared for the fluid's omega gives the same bits as unprepared, and any omega stays right") {
  std::mt19937_64 gen(14);
  mrfluid::trt prepared(0.25), plain(0.25);
  prepared.prepare(1.0 / 0.8);
  for (const double tau : {0.8, 1.7}) {  // the prepared rate, and another one
    for (const bool forced : {false, true}) {
      mrfluid::population_array<mrfluid::D3Q19, double> f;
      const auto ctx = make_context<mrfluid::D3Q19>(gen, f, tau, forced);
      auto a = f, b = f;
      prepared.collide(ctx, a);
      plain.collide(ctx, b);
      CHECK(a == b);
    }
  }
}

TEST_CASE("TRT parameters, tau- and the viscosity the fluid reports") {
  static_assert(mrfluid::CollisionModel<mrfluid::trt, mrfluid::D2Q9, double>);
  static_assert(mrfluid::CollisionModel<mrfluid::trt, mrfluid::D3Q19, float>);
  const mrfluid::trt t;
  CHECK(t.magic() == 3.0 / 16.0);
  CHECK(t.tau_minus(1.0) == doctest::Approx(0.5 + 0.375).epsilon(1e-15));
  CHECK(t.omega_minus(1.0) == doctest::Approx(1.0 / 0.875).epsilon(1e-15));
  CHECK(mrfluid::trt(0.25).tau_minus(0.75) == doctest::Approx(1.5).epsilon(1e-15));
  CHECK_THROWS_WITH_AS(mrfluid::trt(0.0), doctest::Contains("Lambda = 0"), mrfluid::invalid_parameter);
  CHECK_THROWS_AS(mrfluid::trt(-1.0), mrfluid::invalid_parameter);
  CHECK_THROWS_AS(mrfluid::trt(std::nan("")), mrfluid::invalid_parameter);
  using fluid = mrfluid::lattice_fluid<mrfluid::D2Q9, mrfluid::trt>;
  fluid::params p;
  p.extent = {4, 4};
  p.tau = 2.0;
  CHECK(fluid(p).viscosity() == 0.5);  // (tau+ - 1/2)/3, exact in binary
  CHECK(mrfluid::lattice_fluid<mrfluid::D2Q9>(p).viscosity() == 0.5);
}
