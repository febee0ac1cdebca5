// No flow through a solid particle under a body force (lbm/psm.hpp, "Body force and the solid
// operator"). A dense square array of fixed cylinders (Phi = 0.4, 0.5; R ~ 8) is driven by a body
// force g along x to steady Stokes flow.
//
// The leak. Before the fix the solid operators saw the Guo velocity of the whole force,
// u = (j + F/2)/rho, so a fully covered node (B = 1) left the collision with the momentum
// rho u_s + F/2 (seed's operator; Holdych's: rho u_s - (1 - 1/tau) F/2): every solid node handed
// F/2 per step to the streaming, a flow through the particle. With u_B = (j + (1 - B) F/2)/rho
// the post-collision momentum of a B = 1 node is rho u_s exactly. This test checks that on every
// fully covered node of the steady flow (two-lattice scheme: after a step the stored populations
// are the post-collision ones, lattice_fluid::save), and reports the mass that crosses the
// centre line x = L/2 + 1/2 through the rows where both neighbouring nodes are solid, against the
// total flux (before the fix 1.9-12 % here; what remains after it is the exchange that the
// pressure difference across the particle drives through any solid node, -1/2 d(Pi_xx)/dx,
// independent of the force: docs/coupling.md).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

namespace {
// Collects the "populations" section of lattice_fluid::save (Q x nodes, direction-major).
struct population_grabber {
  std::vector<double> pop;
  template <class T>
  void add(const std::string& name, const std::vector<T>& v) {
    if constexpr (std::is_same_v<T, double>) {
      if (name == "populations") pop = v;
    }
  }
  template <class T>
  void add_scalar(const std::string&, T) {}
};

struct leak_result {
  double max_solid_j = 0;       ///< max |post-collision momentum| over fully covered nodes
  double solid_link_flux = 0;   ///< mass crossing the centre line through solid rows, per step
  double link_flux = 0;         ///< mass crossing the centre line, per step
  double g = 0;                 ///< the body force (acceleration; rho0 = 1)
  std::size_t solid_nodes = 0;  ///< fully covered nodes
};

template <class Policy>
leak_result solid_leak(double phi, double r0, double tau) {
  using L9 = mrfluid::D2Q9;
  using fluid_t = mrfluid::lattice_fluid<L9, Policy>;
  const auto L = static_cast<std::size_t>(std::lround(r0 * std::sqrt(std::numbers::pi / phi)));
  const double R = double(L) * std::sqrt(phi / std::numbers::pi);
  const int n = static_cast<int>(L);
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{n, n}, {true, true}});
  cov.build(std::vector<Eigen::Vector2d>{Eigen::Vector2d(0.5 * double(L), 0.5 * double(L))},
            std::vector<double>{R}, std::vector<Eigen::Vector2d>{Eigen::Vector2d::Zero()},
            std::vector<double>{0.0});
  const double nu = (tau - 0.5) / 3.0;
  leak_result res;
  res.g = 1e-6;
  typename fluid_t::params p;
  p.extent = {L, L};
  p.tau = tau;
  p.body_force = {res.g, 0.0};
  fluid_t fluid(p);
  auto superficial = [&] {
    double q = 0;
    for (std::size_t y = 0; y < L; ++y) q += fluid.at({0, y}).rho * fluid.at({0, y}).u[0];
    return q / double(L);
  };
  // Steady state as in psm_cases.hpp (check every t_c / 4, stop at a change < 1e-8 relative).
  const double tc = double(L * L) / (4.0 * std::numbers::pi * std::numbers::pi * nu);
  const auto chunk = std::max<std::size_t>(50, static_cast<std::size_t>(tc / 4));
  psm_cases::run_to_steady(fluid, cov, chunk, 400000, 1e-8, superficial);
  population_grabber grab;
  fluid.save(grab, "");
  const std::size_t N = L * L;
  const auto fstar = [&](std::size_t i, std::size_t x, std::size_t y) { return grab.pop[i * N + x + L * y]; };
  for (std::size_t y = 0; y < L; ++y) {
    for (std::size_t x = 0; x < L; ++x) {
      if (cov.gamma(x + L * y) < 1.0) continue;
      ++res.solid_nodes;
      double jx = 0, jy = 0;
      for (std::size_t i = 0; i < 9; ++i)
        jx += L9::c[i][0] * fstar(i, x, y), jy += L9::c[i][1] * fstar(i, x, y);
      res.max_solid_j = std::max(res.max_solid_j, std::hypot(jx, jy));
    }
  }
  const std::size_t xc = L / 2;
  for (std::size_t y = 0; y < L; ++y) {
    double crossing = 0;  // populations leaving xc to the right minus those leaving xc + 1 to the left
    for (std::size_t i = 0; i < 9; ++i) {
      if (L9::c[i][0] == 1) crossing += fstar(i, xc, y);
      if (L9::c[i][0] == -1) crossing -= fstar(i, xc + 1, y);
    }
    res.link_flux += crossing;
    if (cov.gamma(xc + L * y) >= 1.0 && cov.gamma(xc + 1 + L * y) >= 1.0) res.solid_link_flux += crossing;
  }
  return res;
}

template <class Policy>
void check_no_leak(const char* name) {
  for (const double phi : {0.4, 0.5}) {
    for (const double tau : {0.75, 2.0}) {
      CAPTURE(phi);
      CAPTURE(tau);
      const auto r = solid_leak<Policy>(phi, 8.0, tau);
      MESSAGE(std::string(name) << ", phi = " << phi << ", tau = " << tau << ": " << r.solid_nodes
                                << " solid nodes, max |post-collision j| / (g/2) = "
                                << r.max_solid_j / (0.5 * r.g)
                                << "; crossing the centre line through solid rows / total = "
                                << r.solid_link_flux / r.link_flux);
      REQUIRE(r.solid_nodes > 100);
      // Exactly rho u_s = 0 in exact arithmetic; round-off of populations O(0.4): ~1e-16, i.e.
      // ~1e-10 of g/2 = 5e-7 (before the fix: 1, or 1 - 1/tau for Holdych's operator).
      CHECK(r.max_solid_j < 1e-8 * 0.5 * r.g);
    }
  }
}
}  // namespace

TEST_CASE("psm under a body force: fully covered nodes keep the solid's momentum (BGK fluid)") {
  check_no_leak<mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>>(
      "psm<bgk>, seed's pair");
  check_no_leak<mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::holdych>>(
      "psm<bgk>, solid fraction / Holdych");
}

TEST_CASE("psm under a body force: fully covered nodes keep the solid's momentum (TRT fluid)") {
  check_no_leak<mrfluid::psm<mrfluid::trt, W::noble_torczynski, S::noble_torczynski>>(
      "psm<trt>, seed's pair");
}
