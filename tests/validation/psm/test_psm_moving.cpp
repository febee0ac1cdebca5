// PSM with moving particles: Galilean invariance of the drag, the torque-free rotation of a
// cylinder in Couette flow, and momentum conservation of fluid + particles. Lattice units; 2D
// forces and masses per unit depth (a cylinder), so that fluid and particle momenta are in the
// same units and the exchange can be checked to round-off.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;
using vec2 = Eigen::Vector2d;

namespace {

struct galilean_result {
  double u_fixed, u_moving;  // superficial velocity relative to the cylinder
  double k_fixed, k_moving;  // g L^2 / (mu U) and mean F / ((1 - Phi_B) mu U) ... see below
  double f_fixed, f_mean, f_std;
};

// Square array (one cylinder per periodic L x L cell) driven by a body force g along x. Case A:
// the cylinder is fixed. Case B: the cylinder moves at V = (-w, 0) through the lattice; in its
// frame the problem is case A. The relative superficial velocity U = (P - M V) / N (P the fluid
// momentum, M its mass, N the nodes; in A simply P / N) must agree.
template <class Wt, class So>
galilean_result galilean(double R, std::size_t L, double tau, double w, std::size_t settle,
                         std::size_t window) {
  using policy = mrfluid::psm<mrfluid::bgk, Wt, So>;
  using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, policy>;
  const int n = static_cast<int>(L);
  const double nu = (tau - 0.5) / 3.0, N = double(L * L);
  const double g = w * nu * 16.0 / N;  // U of order w (F/(mu U) ~ 16 at phi ~ 0.05)
  typename fluid_t::params p;
  p.extent = {L, L};
  p.tau = tau;
  p.body_force = {g, 0.0};
  galilean_result res{};
  {  // A: fixed
    mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{n, n}, {true, true}});
    cov.build(std::vector<vec2>{vec2(0.5 * n, 0.5 * n)}, std::vector<double>{R},
              std::vector<vec2>{vec2::Zero()}, std::vector<double>{0.0});
    fluid_t fluid(p);
    fluid.run(settle, cov);
    res.u_fixed = fluid.total_momentum()[0] / N;
    res.f_fixed = mrfluid::sum_hydrodynamic_loads(cov, 1).force[0][0];
  }
  {  // B: moving at -w
    mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{n, n}, {true, true}});
    const vec2 v(-w, 0.0);
    vec2 x(0.5 * n + 0.123, 0.5 * n + 0.317);  // start off-centre in the cell: any phase
    fluid_t fluid(p);
    double sum_u = 0, sum_f = 0, sum_f2 = 0;
    for (std::size_t s = 0; s < settle + window; ++s) {
      cov.build(std::vector<vec2>{x}, std::vector<double>{R}, std::vector<vec2>{v}, std::vector<double>{0.0});
      fluid.step(cov);
      x += v;
      if (x[0] < 0) x[0] += n;
      if (s >= settle) {
        const double f = mrfluid::sum_hydrodynamic_loads(cov, 1).force[0][0];
        sum_f += f, sum_f2 += f * f;
        sum_u += (fluid.total_momentum()[0] - fluid.total_mass() * v[0]) / N;
      }
    }
    const double m = double(window);
    res.u_moving = sum_u / m;
    res.f_mean = sum_f / m;
    res.f_std = std::sqrt(std::max(0.0, sum_f2 / m - res.f_mean * res.f_mean));
  }
  res.k_fixed = g * N / (nu * res.u_fixed);
  res.k_moving = g * N / (nu * res.u_moving);
  return res;
}

}  // namespace

TEST_CASE_TEMPLATE(
    "psm: Galilean invariance, a cylinder moved through the fluid has the drag of the fixed one", P,
    mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>,
    mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::superposition>) {
  // R = 3 (the seed's resolution) in a 24 x 24 cell (phi = 0.049), tau = 0.75, moving at 0.01
  // (Re = 2 R U / nu = 0.7): 100 steps per cell crossed. Settle 8000 steps (~17 relaxation times
  // L^2 / (nu K) of the mean flow), then average over 2000 steps = 20 cells crossed.
  const auto r = galilean<typename P::weighting, typename P::solid_operator>(3.0, 24, 0.75, 0.01, 8000, 2000);
  const std::string name = std::string(P::weighting::name) + " / " + P::solid_operator::name;
  MESSAGE(name << ": F/(mu U) fixed " << r.k_fixed << ", moving " << r.k_moving << " ("
               << 100 * (r.k_moving / r.k_fixed - 1) << " %); force fixed " << r.f_fixed << ", moving mean "
               << r.f_mean << ", std/mean " << r.f_std / r.f_mean);
  CHECK(std::abs(r.k_moving / r.k_fixed - 1) < 0.01);  // the 1 %
  // Force fluctuation as the cylinder crosses cells (reported; bound well above the measured value).
  CHECK(r.f_std / r.f_mean < 0.05);
}

TEST_CASE(
    "psm: a free neutrally buoyant cylinder at the centre of a Couette flow rotates at -gamma_dot / 2") {
  // Channel of H = 64 nodes between walls moving at -+0.01 (gamma_dot = 3.1e-4), periodic x of 64,
  // a free cylinder R = 4 at the centre with the fluid's density (per unit depth: M = pi R^2,
  // I = M R^2 / 2), explicit Euler coupling. Re_p = gamma_dot R^2 / nu = 0.03. Started from the
  // linear profile.
  using policy = mrfluid::psm<>;
  using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, policy>;
  const std::size_t L = 64, H = 64;
  const double tau = 1.0, uw = 0.01, R = 4.0;
  const double gdot = 2 * uw / double(H);
  fluid_t::params p;
  p.extent = {L, H};
  p.tau = tau;
  p.boundary[1].walls = true;
  p.boundary[1].lower_velocity = {-uw, 0.0};
  p.boundary[1].upper_velocity = {uw, 0.0};
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{int(L), int(H)}, {true, false}});
  fluid_t fluid(p);
  fluid.initialize([&](const fluid_t::coordinates& c) {
    return fluid_t::state{1.0, {-uw + gdot * (double(c[1]) + 0.5), 0.0}};
  });
  const double M = std::numbers::pi * R * R, I = 0.5 * M * R * R;
  vec2 x(0.5 * double(L), 0.5 * double(H)), v = vec2::Zero();
  double w = 0;
  std::vector<double> history;
  for (std::size_t s = 0; s < 10000; ++s) {
    cov.build(std::vector<vec2>{x}, std::vector<double>{R}, std::vector<vec2>{v}, std::vector<double>{w});
    fluid.step(cov);
    const auto loads = mrfluid::sum_hydrodynamic_loads(cov, 1);
    v += loads.force[0] / M;  // explicit Euler in lattice units (dt = 1)
    w += loads.torque[0] / I;
    x += v;
    if (s % 1000 == 999) history.push_back(w);
  }
  // Simple shear u = gamma_dot y has vorticity -gamma_dot: the torque-free cylinder turns clockwise.
  const double ratio = -w / (0.5 * gdot);
  MESSAGE("omega / (gamma_dot / 2) = " << ratio << " (after 10000 steps; 1000 steps earlier "
                                       << -history[history.size() - 2] / (0.5 * gdot)
                                       << "), drift of the centre "
                                       << (x - vec2(0.5 * double(L), 0.5 * double(H))).norm());
  // The 2 % (measured -0.73 %: confinement R/H = 1/16 and resolution). The rate settles on
  // the spin-up time; 8000 steps already agree with 40000 to 1e-6.
  CHECK(std::abs(ratio - 1) < 0.02);
  CHECK(std::abs(history.back() / history[history.size() - 2] - 1) < 1e-4);  // steady
  CHECK((x - vec2(0.5 * double(L), 0.5 * double(H))).norm() < 0.05);  // stays at the centre by symmetry
}

TEST_CASE("psm: fluid + free particles in a periodic box conserve momentum to round-off over 10^4 steps") {
  // Three free cylinders (two of them touching: shared cells) launched through fluid at rest, no
  // external force. Fluid momentum: sum of rho u over the nodes (lattice_fluid::total_momentum);
  // particle momentum M V per unit depth, M = rho_p pi R^2. The PSM exchange is exact, so the sum
  // may change by round-off only.
  using policy = mrfluid::psm<>;
  using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, policy>;
  const std::size_t L = 48;
  fluid_t::params p;
  p.extent = {L, L};
  p.tau = 0.75;
  mrfluid::solid_coverage<2> cov(mrfluid::lattice_extent<2>{{int(L), int(L)}, {true, true}});
  fluid_t fluid(p);
  std::vector<vec2> x{vec2(12.3, 20.1), vec2(17.9, 20.4), vec2(35.0, 33.3)};
  std::vector<vec2> v{vec2(0.02, 0.01), vec2(-0.01, 0.015), vec2(0.0, -0.03)};
  std::vector<double> w{0.001, -0.002, 0.0}, r{2.9, 2.9, 3.5};
  std::vector<double> m;
  for (std::size_t k = 0; k < 3; ++k) m.push_back(2.0 * std::numbers::pi * r[k] * r[k]);  // rho_p = 2
  auto total = [&] {
    const auto pf = fluid.total_momentum();
    vec2 t(pf[0], pf[1]);
    for (std::size_t k = 0; k < 3; ++k) t += m[k] * v[k];
    return t;
  };
  const vec2 p0 = total();
  double worst = 0, fluid_share = 0;
  for (std::size_t s = 0; s < 10000; ++s) {
    cov.build(x, r, v, w);
    fluid.step(cov);
    const auto loads = mrfluid::sum_hydrodynamic_loads(cov, 3);
    for (std::size_t k = 0; k < 3; ++k) {
      v[k] += loads.force[k] / m[k];
      w[k] += loads.torque[k] / (0.5 * m[k] * r[k] * r[k]);
      x[k] += v[k];
      for (int a = 0; a < 2; ++a) x[k][a] -= double(L) * std::floor(x[k][a] / double(L));
    }
    if (s % 500 == 499) {
      worst = std::max(worst, (total() - p0).norm());
      fluid_share = fluid.total_momentum()[1];
    }
  }
  MESSAGE("initial momentum " << p0.transpose() << ", worst drift " << worst << ", fluid y-momentum now "
                              << fluid_share);
  CHECK(std::abs(fluid_share) > 0.1 * std::abs(p0[1]));  // momentum really was exchanged
  // Round-off only. Each step rounds every population update f + delta (|f| <= 0.45, eps = 1.1e-16),
  // so fluid momentum is conserved per step to at most N Q eps f_max ~ 2304 * 9 * 5e-17 ~ 1e-12,
  // i.e. 1e-8 over 10^4 steps if the roundings were all biased alike. Measured: 7e-13 to 1.6e-11
  // depending on how the compiler schedules the kernel, growing linearly (rounding of f + delta is
  // slightly biased when delta keeps its sign). A real leak is far larger: the particles hand over
  // momentum ~1e-4 per step, so a force error of 1e-6 relative would leak ~1e-6 over the run.
  CHECK(worst < 1e-9);
}
