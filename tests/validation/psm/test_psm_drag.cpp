// Drag on a periodic square array of fixed cylinders in Stokes flow against Sangani & Acrivos
// (1982), the fast subset of the default suite (the full sweep is test_psm_drag_sweep.cpp, label
// long). Normalisation (Sangani & Acrivos 1982; Zick & Homsy 1982): the drag per cell is the driving force
// over the whole cell, g L^2, and U is the superficial velocity (the flux through a column free of solid over
// the cell width); F/(mu U) per unit length. Re = 2 R U / nu ~ 0.02-0.04 (Stokes flow to 1e-3).
#include <doctest/doctest.h>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

namespace {
void report(const char* name, const psm_cases::drag_result& r) {
  MESSAGE(std::string(name) << ": R = " << r.radius << ", L = " << r.length << ", F/(mu U) = " << r.drag
                            << " vs " << r.reference << " (error " << 100 * r.error
                            << " %), momentum balance " << r.balance << ", " << r.steps
                            << " steps, Re = " << r.reynolds << ", " << r.seconds << " s");
}
}  // namespace

TEST_CASE("psm drag, seed's combination, R = 8, phi = 0.2, tau = 0.75: within 3 % of Sangani-Acrivos") {
  const auto r = psm_cases::cylinder_array_drag<W::noble_torczynski, S::noble_torczynski>(0.2, 8.0, 0.75);
  report("seed (NT weighting, NT operator)", r);
  // The bound; measured -1.17 % (-1.35 % before the body-force fix of lbm/psm.hpp). R = 8 resolves
  // the cylinder well enough that the PSM's sub-cell boundary error is ~1 %.
  CHECK(std::abs(r.error) < 0.03);
  // At steady state the PSM force on the cylinder equals the body force put into the fluid; the
  // residual is the distance from steady state (the run stops when U changes < 1e-6 per t_c/4).
  CHECK(std::abs(r.balance) < 1e-4);
}

TEST_CASE(
    "psm drag at the seed's resolution R = 3 (phi = 0.1, tau = 0.75): seed's combination low, superposition "
    "close") {
  const auto seed = psm_cases::cylinder_array_drag<W::noble_torczynski, S::noble_torczynski>(0.1, 3.0, 0.75);
  report("seed (NT weighting, NT operator)", seed);
  // Expected several percent low at R = 3 (measured -7.39 %; -7.6 % before the body-force fix): the NT
  // operator's effective hydrodynamic radius is below the geometric one at coarse resolution. Bound: low, by
  // < 12 %.
  CHECK(seed.error < -0.02);
  CHECK(seed.error > -0.12);
  CHECK(std::abs(seed.balance) < 1e-4);
  const auto best = psm_cases::cylinder_array_drag<W::noble_torczynski, S::superposition>(0.1, 3.0, 0.75);
  report("recommended at low resolution (NT weighting, superposition operator)", best);
  // Measured -0.38 %; every fraction 0.05-0.2 at tau = 0.75 is within 1 % (docs/coupling.md).
  CHECK(std::abs(best.error) < 0.02);
  CHECK(std::abs(best.balance) < 1e-4);
}

TEST_CASE("psm<trt> at large tau: the drag error stays flat where BGK-PSM's grows (R = 8, phi = 0.2)") {
  // docs/coupling.md, table "BGK vs TRT": with BGK the error grows with tau for every operator
  // (superposition: +1.0 % at tau = 0.75, -10.4 % at 2, -41.7 % at 5); with TRT (Lambda = 3/16)
  // and the superposition operator it stays within 1.02 % up to tau = 5 (measured -0.23, -0.36,
  // -0.69, -1.02 %). 1.5 % leaves room for the steady-state residual (< 1e-5) and nothing else.
  for (const double tau : {0.75, 1.0, 2.0, 5.0}) {
    CAPTURE(tau);
    const auto r =
        psm_cases::cylinder_array_drag<W::noble_torczynski, S::superposition, mrfluid::trt>(0.2, 8.0, tau);
    report("psm<trt>, NT weighting, superposition operator", r);
    CHECK(std::abs(r.error) < 0.015);
    CHECK(std::abs(r.balance) < 1e-4);
  }
  // The seed's pair also gains from TRT, though its error still grows: at tau = 5 -14.3 % against
  // BGK's -46.8 % (measured). Checked: TRT's error below half of BGK's.
  const auto seed_bgk =
      psm_cases::cylinder_array_drag<W::noble_torczynski, S::noble_torczynski>(0.2, 8.0, 5.0);
  const auto seed_trt =
      psm_cases::cylinder_array_drag<W::noble_torczynski, S::noble_torczynski, mrfluid::trt>(0.2, 8.0, 5.0);
  report("psm<bgk>, seed's pair, tau = 5", seed_bgk);
  report("psm<trt>, seed's pair, tau = 5", seed_trt);
  CHECK(std::abs(seed_trt.error) < 0.5 * std::abs(seed_bgk.error));
}
