// The D3Q19 sphere array at R = 8 (label long: ~1e9 node updates): the seed's pair and the two
// alternatives that do best in 2D, against Zick & Homsy (1982). See test_psm_sphere_array.cpp.
#include <doctest/doctest.h>

#include <string>

#include "psm_cases.hpp"

namespace W = mrfluid::psm_weighting;
namespace S = mrfluid::psm_solid;

TEST_CASE_TEMPLATE("psm D3Q19: simple cubic sphere array at R = 8 vs Zick-Homsy (long)", P,
                   mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::noble_torczynski>,
                   mrfluid::psm<mrfluid::bgk, W::noble_torczynski, S::superposition>,
                   mrfluid::psm<mrfluid::bgk, W::solid_fraction, S::holdych>) {
  for (const double phi : {0.064, 0.125}) {
    const auto r =
        psm_cases::sphere_array_drag<typename P::weighting, typename P::solid_operator>(phi, 8.0, 0.75);
    const std::string name = std::string(P::weighting::name) + " / " + P::solid_operator::name;
    MESSAGE(name << ": phi = " << phi << ", R = " << r.radius << ", K = " << r.drag << " vs " << r.reference
                 << " (" << 100 * r.error << " %), balance " << r.balance);
    // Measured (docs/coupling.md): all within 2.4 %; 3 % bound as for the 2D seed's pair at R = 8.
    CHECK(std::abs(r.error) < 0.03);
    CHECK(std::abs(r.balance) < 1e-4);
  }
}
