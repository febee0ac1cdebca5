// PSM on both streaming schemes and in float: the AA pattern must give the two-lattice results to
// the last bit (lattice_fluid's contract, which PSM must not break), and float must agree with
// double to float accuracy.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "psm_cases.hpp"

using vec2 = Eigen::Vector2d;

namespace {
template <class Streaming, class Real>
struct moving_run {
  std::vector<Eigen::Matrix<Real, 2, 1>> force;
  std::array<double, 2> momentum;
};

// Two free-moving cylinders in a periodic 40 x 32 box with a body force, 400 steps.
template <class Streaming, class Real>
moving_run<Streaming, Real> run(std::size_t steps) {
  using vec = Eigen::Matrix<Real, 2, 1>;
  using policy = mrfluid::psm<mrfluid::bgk, mrfluid::psm_weighting::noble_torczynski,
                              mrfluid::psm_solid::noble_torczynski>;
  using fluid_t = mrfluid::lattice_fluid<mrfluid::D2Q9, policy, Real, Streaming>;
  mrfluid::solid_coverage<2, Real> cov(mrfluid::lattice_extent<2>{{40, 32}, {true, true}});
  typename fluid_t::params p;
  p.extent = {40, 32};
  p.tau = Real(0.8);
  p.body_force = {Real(1e-5), Real(0)};
  fluid_t fluid(p);
  std::vector<vec> x{vec(Real(10.3), Real(15.2)), vec(Real(16.1), Real(15.9))},
      v{vec(Real(0.01), Real(0)), vec::Zero()};
  std::vector<Real> r{Real(3), Real(3)}, w{Real(0), Real(0.001)};
  const Real m = Real(2) * Real(std::numbers::pi) * Real(9);
  moving_run<Streaming, Real> out;
  for (std::size_t s = 0; s < steps; ++s) {
    cov.build(x, r, v, w);
    fluid.step(cov);
    const auto loads = mrfluid::sum_hydrodynamic_loads(cov, 2);
    for (std::size_t k = 0; k < 2; ++k) {
      v[k] += loads.force[k] / m;
      w[k] += loads.torque[k] / (Real(0.5) * m * Real(9));
      x[k] += v[k];
    }
    out.force = loads.force;
  }
  out.momentum = fluid.total_momentum();
  return out;
}
}  // namespace

TEST_CASE("psm: the AA pattern reproduces the two-lattice run bit for bit, with moving particles") {
  const auto a = run<mrfluid::two_lattice, double>(400);
  const auto b = run<mrfluid::aa_pattern, double>(400);
  CHECK(a.force[0] == b.force[0]);
  CHECK(a.force[1] == b.force[1]);
  CHECK(a.momentum == b.momentum);
}

TEST_CASE("psm: float agrees with double to float accuracy") {
  const auto d = run<mrfluid::two_lattice, double>(400);
  const auto f = run<mrfluid::two_lattice, float>(400);
  for (std::size_t k = 0; k < 2; ++k) {
    const double scale = d.force[k].norm();
    REQUIRE(scale > 0);
    // Populations ~ 1/9 in float (eps 6e-8) carry forces of ~1e-4: relative error ~1e-3 after 400 steps.
    CHECK((f.force[k].template cast<double>() - d.force[k]).norm() < 5e-3 * scale);
  }
}
