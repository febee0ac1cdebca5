// Equilibrium, Guo forcing and BGK: moments checked directly.
#include <doctest/doctest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>
#include <mrfluid/lbm/bgk.hpp>
#include <mrfluid/lbm/equilibrium.hpp>
#include <mrfluid/lbm/forcing.hpp>
#include <mrfluid/lbm/macroscopic.hpp>
#include <mrfluid/lbm/populations.hpp>

namespace {
template <class L>
void check_equilibrium_moments() {
  constexpr auto D = std::size_t(L::d);
  std::array<double, D> u{};
  for (std::size_t a = 0; a < D; ++a) u[a] = 0.03 * double(a + 1);
  const double rho = 1.07;
  const auto feq = mrfluid::equilibria<L>(rho, u);
  double r;
  std::array<double, D> j;
  mrfluid::moments<L>(feq, r, j);
  // Tolerance 1e-15: sums of 9-19 terms of size <= 0.5, each rounded once.
  CHECK(std::abs(r - rho) < 1e-15);
  for (std::size_t a = 0; a < D; ++a) CHECK(std::abs(j[a] - rho * u[a]) < 1e-15);
  // Second moment: sum f c_a c_b = rho cs^2 delta + rho u_a u_b.
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = 0; b < D; ++b) {
      double p = 0;
      for (std::size_t i = 0; i < feq.size(); ++i) p += feq[i] * L::c[i][a] * L::c[i][b];
      CHECK(std::abs(p - (rho * u[a] * u[b] + (a == b ? rho / 3.0 : 0.0))) < 1e-15);
    }
}

// equilibria computes opposite directions together; each value must be equilibrium<L, i>'s bit
// for bit (the PSM and initialisation results depend on it), zero and signed velocities included.
template <class L>
void check_equilibria_match_single() {
  constexpr auto D = std::size_t(L::d);
  std::uint64_t s = 0x9e3779b97f4a7c15ULL;
  const auto next = [&s] {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    return double(s >> 11) * 0x1.0p-53;  // [0, 1)
  };
  for (int k = 0; k < 20000; ++k) {
    std::array<double, D> u{};
    for (std::size_t a = 0; a < D; ++a)
      u[a] = std::size_t(k % 7) == a ? 0.0 : (next() - 0.5) * (k % 3 == 0 ? 1e-9 : 0.3);
    const double rho = 0.5 + next();
    const auto feq = mrfluid::equilibria<L>(rho, u);
    double usq = -0.0;
    for (const double ua : u) usq += ua * ua;
    bool same = true;
    mrfluid::unroll<std::size_t(L::q)>([&](auto i) {
      const double one = mrfluid::equilibrium<L, i>(rho, u, 1.5 * usq);
      same = same && std::bit_cast<std::uint64_t>(one) == std::bit_cast<std::uint64_t>(feq[i]);
    });
    CHECK(same);
  }
}

template <class L>
void check_guo_source() {
  constexpr auto D = std::size_t(L::d);
  std::array<double, D> u{}, F{};
  for (std::size_t a = 0; a < D; ++a) {
    u[a] = 0.02 * double(a + 1);
    F[a] = 1e-3 * double(2 * a + 1);
  }
  double uF = 0;
  for (std::size_t a = 0; a < D; ++a) uF += u[a] * F[a];
  std::array<double, std::size_t(L::q)> S{};
  mrfluid::unroll<std::size_t(L::q)>([&](auto i) { S[i] = mrfluid::guo_source<L, i>(u, F, uF); });
  double m0;
  std::array<double, D> m1;
  mrfluid::moments<L>(S, m0, m1);
  // Guo's source has zero mass and momentum F (second moment u F + F u, not checked here).
  CHECK(std::abs(m0) < 1e-17);
  for (std::size_t a = 0; a < D; ++a) CHECK(std::abs(m1[a] - F[a]) < 1e-17);
}
}  // namespace

TEST_CASE("equilibrium moments: density, momentum, momentum flux") {
  check_equilibrium_moments<mrfluid::D2Q9>();
  check_equilibrium_moments<mrfluid::D3Q19>();
}

TEST_CASE("equilibria: every direction bit for bit equilibrium<L, i>") {
  check_equilibria_match_single<mrfluid::D2Q9>();
  check_equilibria_match_single<mrfluid::D3Q19>();
}

TEST_CASE("Guo source: zero mass, momentum F") {
  check_guo_source<mrfluid::D2Q9>();
  check_guo_source<mrfluid::D3Q19>();
}

TEST_CASE("BGK conserves mass and adds exactly F to the momentum") {
  using L = mrfluid::D2Q9;
  std::array<double, 9> f{0.41, 0.12, 0.10, 0.11, 0.105, 0.027, 0.03, 0.026, 0.028};
  double rho;
  std::array<double, 2> j;
  mrfluid::moments<L>(f, rho, j);
  const std::array<double, 2> F{1e-4, -2e-4};
  mrfluid::collision_context<L, double> ctx{0, rho, mrfluid::guo_velocity(j, rho, F), F, 1.0 / 0.8};
  mrfluid::bgk{}.collide(ctx, f);
  double rho2;
  std::array<double, 2> j2;
  mrfluid::moments<L>(f, rho2, j2);
  CHECK(std::abs(rho2 - rho) < 1e-15);             // a few ulps of rho ~ 1
  CHECK(std::abs(j2[0] - (j[0] + F[0])) < 1e-16);  // ulps of |j| ~ 0.01
  CHECK(std::abs(j2[1] - (j[1] + F[1])) < 1e-16);
}

TEST_CASE("stateless bgk costs no storage and satisfies CollisionModel") {
  static_assert(std::is_empty_v<mrfluid::bgk>);
  static_assert(mrfluid::CollisionModel<mrfluid::bgk, mrfluid::D2Q9, double>);
  static_assert(mrfluid::CollisionModel<mrfluid::bgk, mrfluid::D3Q19, float>);
  static_assert(!mrfluid::CollisionModel<int, mrfluid::D2Q9, double>);
  CHECK(mrfluid::lattice_viscosity(0.8) == doctest::Approx(0.1));
}

TEST_CASE("relaxation time from physical units (seed Eq. 3.10) and its input checks") {
  // Seed Section 6.2: h = 0.5 um, nu = 1e-4 m^2/s, dt = 2.0833e-10 s gives tau = 0.75.
  CHECK(mrfluid::tau_from_viscosity(1e-4, 0.5e-6, 0.25 * 0.25e-12 / 3e-4) == doctest::Approx(0.75));
  CHECK_THROWS_WITH_AS((void)mrfluid::tau_from_viscosity(0.0, 1e-6, 1e-9), doctest::Contains("nu = 0"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::tau_from_viscosity(1e-4, -1e-6, 1e-9), doctest::Contains("h = -1e-06"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::tau_from_viscosity(1e-4, 1e-6, 0.0), doctest::Contains("dt = 0"),
                       mrfluid::invalid_parameter);
  CHECK_THROWS_WITH_AS((void)mrfluid::lattice_viscosity(0.5), doctest::Contains("tau = 0.5"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("population storage: aligned, padded so power-of-two arrays do not alias in 4 KiB") {
  const mrfluid::population_storage<double> s(19, 128 * 128 * 128);
  CHECK(s.stride() >= 128 * 128 * 128 + 8);  // at least one cache line of padding per array
  for (std::size_t i = 0; i < 19; ++i) {
    CHECK(reinterpret_cast<std::uintptr_t>(s[i]) % 64 == 0);
    for (std::size_t j = 0; j < i; ++j) {
      const auto di = reinterpret_cast<std::uintptr_t>(s[i]) % 4096,
                 dj = reinterpret_cast<std::uintptr_t>(s[j]) % 4096;
      CHECK(di != dj);
    }
  }
  CHECK(s[3][0] == 0.0);
  CHECK_THROWS_AS(mrfluid::population_storage<float>(9, 0), mrfluid::invalid_parameter);
}
