// Mass and momentum conservation on a fully periodic box.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "lbm_test_util.hpp"

using namespace lbm_test;

// 1e-12 relative over 1e4 steps (issue 2). Streaming moves values unchanged; BGK conserves mass
// exactly in exact arithmetic, so only round-off of the collision (~1e-16 relative per node update,
// unbiased, because bgk takes f_0^eq = rho - sum_{i>0} f_i^eq) accumulates: ~1e-16 sqrt(1e4 x 192)
// ~ 1e-13 at worst; observed 7.8e-15 (D2Q9), 5e-16 (D3Q19).
// TRT (t*_ types) conserves mass exactly in exact arithmetic as well (the symmetric parts of f - f^eq
// sum to zero, f_0^eq = rho minus the others): the same bound holds.
TEST_CASE_TEMPLATE("mass is conserved to 1e-12 over 1e4 steps on a periodic box", F, d2_double_pull,
                   d2_double_aa, d3_double_aa, t2_double_pull, t2_double_aa, t3_double_aa) {
  F f = perturbed_box<F>(0.0);
  const double m0 = f.total_mass();
  f.run(10000);
  const double rel = std::abs(f.total_mass() - m0) / m0;
  MESSAGE("relative mass change " << rel);
  CHECK(rel < 1e-12);
}

// Float: the total is summed in double, but each collision rounds Q float populations
// (~3e-8 relative each), not quite unbiased for a smooth field: observed 2.3e-6 after 1e4 steps.
// 1e-5 bounds it with margin; a real mass leak would show up far above that.
TEST_CASE_TEMPLATE("mass conservation in float", F, d2_float_pull, d2_float_aa) {
  F f = perturbed_box<F>(0.0);
  const double m0 = f.total_mass();
  f.run(10000);
  const double rel = std::abs(f.total_mass() - m0) / m0;
  MESSAGE("float: relative mass change " << rel);
  CHECK(rel < 1e-5);
}

// Momentum: without forcing the total stays constant; with a uniform body-force density F the
// Guo scheme adds exactly F per node per step. Tolerance 1e-12 relative to |J| ~ 4: round-off. TRT
// splits the Guo source into its even (1 - w+/2) and odd (1 - w-/2) parts; the odd part carries the
// momentum and the shift F/2 relaxes with w-, so it too adds exactly F per node per step.
TEST_CASE_TEMPLATE("momentum is conserved without forcing and grows by N F per step with it", F,
                   d2_double_pull, d2_double_aa, d3_double_pull, t2_double_pull, t2_double_aa,
                   t3_double_pull) {
  F f = perturbed_box<F>(0.0);
  const auto j0 = f.total_momentum();
  f.run(2000);
  const auto j1 = f.total_momentum();
  for (std::size_t a = 0; a < F::D; ++a) CHECK(std::abs(j1[a] - j0[a]) < 1e-12 * std::abs(j0[0]));

  const double force = 1e-6;
  F g = perturbed_box<F>(force);
  const auto k0 = g.total_momentum();
  g.run(2000);
  const auto k1 = g.total_momentum();
  const double expected = 2000.0 * double(g.node_count()) * force;
  CHECK(std::abs((k1[0] - k0[0]) - expected) < 1e-10 * std::abs(k0[0]));
  CHECK(std::abs(k1[1] - k0[1]) < 1e-12 * std::abs(k0[0]));
}
