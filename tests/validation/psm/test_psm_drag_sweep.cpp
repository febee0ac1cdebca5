// The full drag sweep behind the table in docs/coupling.md (label long): every weighting x solid
// operator at tau = 0.75, and the seed's combination (plus the two best alternatives) at tau = 1
// and 1.5, at solid fractions 0.05, 0.1, 0.2 and radii 3 (the seed's resolution) and 8, against
// Sangani & Acrivos (1982). Normalisation as in test_psm_drag.cpp. Prints a markdown table.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

namespace {
struct row {
  std::string name;
  double tau, r0;
  double err[3];
  double worst_balance;
};

template <class Wt, class So>
row sweep(double tau, double r0) {
  row out{std::string(Wt::name) + " / " + So::name, tau, r0, {0, 0, 0}, 0};
  const double phis[3] = {0.05, 0.1, 0.2};
  for (int k = 0; k < 3; ++k) {
    const auto r = psm_cases::cylinder_array_drag<Wt, So>(phis[k], r0, tau);
    out.err[k] = r.error;
    out.worst_balance = std::max(out.worst_balance, std::abs(r.balance));
  }
  std::printf("| %-36s | %4.2f | %g | %+6.2f %% | %+6.2f %% | %+6.2f %% |\n", out.name.c_str(), tau, r0,
              100 * out.err[0], 100 * out.err[1], 100 * out.err[2]);
  std::fflush(stdout);
  return out;
}

template <class Wt, class So>
void both_radii(double tau, std::vector<row>& rows) {
  rows.push_back(sweep<Wt, So>(tau, 3.0));
  rows.push_back(sweep<Wt, So>(tau, 8.0));
}
}  // namespace

TEST_CASE("psm drag sweep: all combinations vs Sangani-Acrivos (long)") {
  std::printf(
      "| weighting / solid operator | tau | R | phi = 0.05 | phi = 0.1 | phi = 0.2 "
      "|\n|---|---|---|---|---|---|\n");
  std::vector<row> rows;
  both_radii<W::noble_torczynski, S::noble_torczynski>(0.75, rows);
  both_radii<W::noble_torczynski, S::holdych>(0.75, rows);
  both_radii<W::noble_torczynski, S::superposition>(0.75, rows);
  both_radii<W::solid_fraction, S::noble_torczynski>(0.75, rows);
  both_radii<W::solid_fraction, S::holdych>(0.75, rows);
  both_radii<W::solid_fraction, S::superposition>(0.75, rows);
  for (const double tau : {1.0, 1.5}) {
    both_radii<W::noble_torczynski, S::noble_torczynski>(tau, rows);
    both_radii<W::noble_torczynski, S::superposition>(tau, rows);
    both_radii<W::solid_fraction, S::holdych>(tau, rows);
  }
  for (const auto& r : rows) {
    CAPTURE(r.name);
    CAPTURE(r.tau);
    CAPTURE(r.r0);
    // Momentum balance: the cylinder's PSM force equals the body force input at steady state.
    CHECK(r.worst_balance < 1e-4);
    // No combination is off by more than 50 % even at R = 3, tau = 1.5 (measured worst -45 %).
    for (const double e : r.err) CHECK(std::abs(e) < 0.5);
  }
  // The bound: the seed's combination at R = 8 and tau <= 0.75 within 3 % at all fractions.
  const auto& seed8 = rows[1];
  REQUIRE(seed8.r0 == 8.0);
  for (const double e : seed8.err) CHECK(std::abs(e) < 0.03);
  // The recommendation of docs/coupling.md: NT weighting + superposition within 1.5 % at tau = 0.75
  // at both radii (measured worst 1.04 %).
  for (const int k : {4, 5}) {
    for (const double e : rows[static_cast<std::size_t>(k)].err) CHECK(std::abs(e) < 0.015);
  }
}

namespace {
template <class Wt, class So, class Fluid>
row sweep_fluid(const char* fluid, double tau) {
  row out{std::string(fluid) + " " + Wt::name + " / " + So::name, tau, 8.0, {0, 0, 0}, 0};
  const double phis[3] = {0.05, 0.1, 0.2};
  for (int k = 0; k < 3; ++k) {
    const auto r = psm_cases::cylinder_array_drag<Wt, So, Fluid>(phis[k], 8.0, tau);
    out.err[k] = r.error;
    out.worst_balance = std::max(out.worst_balance, std::abs(r.balance));
  }
  std::printf("| %-40s | %4.2f | 8 | %+6.2f %% | %+6.2f %% | %+6.2f %% |\n", out.name.c_str(), tau,
              100 * out.err[0], 100 * out.err[1], 100 * out.err[2]);
  std::fflush(stdout);
  return out;
}
}  // namespace

TEST_CASE("psm drag sweep: BGK vs TRT at tau = 0.75, 1, 2, 5, R = 8 (long)") {
  // The "BGK vs TRT" table of docs/coupling.md.
  std::printf(
      "| fluid weighting / solid operator | tau | R | phi = 0.05 | phi = 0.1 | phi = 0.2 "
      "|\n|---|---|---|---|---|---|\n");
  for (const double tau : {0.75, 1.0, 2.0, 5.0}) {
    const auto seed_bgk = sweep_fluid<W::noble_torczynski, S::noble_torczynski, mrfluid::bgk>("bgk", tau);
    const auto seed_trt = sweep_fluid<W::noble_torczynski, S::noble_torczynski, mrfluid::trt>("trt", tau);
    const auto sup_bgk = sweep_fluid<W::noble_torczynski, S::superposition, mrfluid::bgk>("bgk", tau);
    const auto sup_trt = sweep_fluid<W::noble_torczynski, S::superposition, mrfluid::trt>("trt", tau);
    CAPTURE(tau);
    for (const auto* r : {&seed_bgk, &seed_trt, &sup_bgk, &sup_trt}) CHECK(r->worst_balance < 1e-4);
    // TRT with the superposition operator: measured worst 1.02 % (tau = 5, phi = 0.2).
    for (const double e : sup_trt.err) CHECK(std::abs(e) < 0.015);
    // From tau = 2 on, TRT at most half of BGK's error for either operator (measured ratios 0.26-0.43
    // for the seed's pair, <= 0.07 for superposition).
    if (tau >= 2.0) {
      for (int k = 0; k < 3; ++k) {
        CHECK(std::abs(seed_trt.err[k]) < 0.5 * std::abs(seed_bgk.err[k]));
        CHECK(std::abs(sup_trt.err[k]) < 0.5 * std::abs(sup_bgk.err[k]));
      }
    }
  }
}
