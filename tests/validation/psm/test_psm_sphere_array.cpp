// The D3Q19 counterpart of the cylinder-array test: drag on a simple cubic array of fixed spheres
// in Stokes flow against Zick & Homsy (1982), K = F / (6 pi mu R U), F = g L^3 the driving force
// over the whole cell, U the superficial velocity (flux through the plane farthest from the sphere
// over L^2). Re = 2 R U / nu ~ 0.02. Solid fraction from the sphere-cube quadrature
// (coupling/solid_fraction.hpp, 1e-6 of a cell).
#include <doctest/doctest.h>

#include <string>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

namespace {
void report(const std::string& name, const psm_cases::drag_result& r) {
  MESSAGE(name << ": R = " << r.radius << ", L = " << r.length << ", K = " << r.drag << " vs " << r.reference
               << " (error " << 100 * r.error << " %), momentum balance " << r.balance << ", " << r.steps
               << " steps, " << r.seconds << " s");
}
}  // namespace

TEST_CASE("psm D3Q19: simple cubic sphere array at R = 4, phi = 0.064 and 0.125, tau = 0.75 vs Zick-Homsy") {
  for (const double phi : {0.064, 0.125}) {
    CAPTURE(phi);
    const auto seed = psm_cases::sphere_array_drag<W::noble_torczynski, S::noble_torczynski>(phi, 4.0, 0.75);
    report("seed (NT weighting, NT operator)", seed);
    const auto best = psm_cases::sphere_array_drag<W::noble_torczynski, S::superposition>(phi, 4.0, 0.75);
    report("NT weighting, superposition operator", best);
    // Measured: seed -7.2 % / -9.4 % (-7.3 % / -9.8 % before the body-force fix), NT/superposition -0.36 % /
    // -0.57 %. As in 2D the seed's pair is low at coarse resolution; bounds leave room for the sphere-cube
    // quadrature and steady-state residuals (both < 1e-5) and nothing else.
    CHECK(seed.error < 0.0);
    CHECK(seed.error > -0.15);
    CHECK(std::abs(best.error) < 0.02);
    CHECK(std::abs(seed.balance) < 1e-4);
    CHECK(std::abs(best.balance) < 1e-4);
  }
}
