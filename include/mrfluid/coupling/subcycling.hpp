// Subcycling of the DEM integration inside one fluid step (seed Section 4, Eq. 4.1).
//
// The fluid advances by dt, the particles need a step no larger than dt_D (their critical step
// times a safety factor). The particles therefore take n_s sub-steps of dt_s = dt / n_s inside
// one fluid step, with the hydrodynamic force held fixed. mrfluid uses the smallest such n_s:
//
//   n_s = min { n >= 1 : dt / n <= dt_D } = max(1, ceil(dt / dt_D)).
//
// The seed prints n_s = ceil(dt / dt_D) + 1 (Eq. 4.1), which never equals the smallest choice
// and always takes one sub-step too many; with its own numbers (dt = 2.08e-10 s, dt_D =
// 1.67e-10 s, Section 6.2) Eq. 4.1 gives 3, the physical rule gives 2, and the text says "no
// subcycling is required" (n_s = 1), which would run the particles at 1.25 dt_D, above the
// stated limit. See docs/coupling.md and the typo list in docs/theory.md.
#pragma once

#include <cmath>
#include <limits>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// The smallest number of DEM sub-steps n >= 1 with fluid_dt / n <= dem_dt (the comparison done
/// in floating point exactly as written, so an integer ratio is not rounded up by one).
[[nodiscard]] inline int subcycle_count(double fluid_dt, double dem_dt) {
  require(std::isfinite(fluid_dt) && fluid_dt > 0.0, "fluid_dt", fluid_dt, "must be positive and finite [s]");
  require(std::isfinite(dem_dt) && dem_dt > 0.0, "dem_dt", dem_dt, "must be positive and finite [s]");
  const double ratio = fluid_dt / dem_dt;
  require(ratio < 1e9, "fluid_dt / dem_dt", ratio,
          "more than 1e9 DEM sub-steps per fluid step: check the units of the two time steps");
  int n = ratio <= 1.0 ? 1 : static_cast<int>(std::ceil(ratio));
  while (n > 1 && fluid_dt / static_cast<double>(n - 1) <= dem_dt) --n;  // ceil rounded up by round-off
  while (fluid_dt / static_cast<double>(n) > dem_dt) ++n;                // ... or down
  return n;
}

/// The DEM sub-step dt / n_s for the count above.
[[nodiscard]] inline double subcycle_time_step(double fluid_dt, double dem_dt) {
  return fluid_dt / static_cast<double>(subcycle_count(fluid_dt, dem_dt));
}

/// Eq. 4.1 exactly as printed in the seed, n_s = ceil(dt / dt_D) + 1; kept only to document and
/// test the discrepancy. Use subcycle_count.
[[nodiscard]] inline int seed_eq_4_1_as_printed(double fluid_dt, double dem_dt) {
  require(std::isfinite(fluid_dt) && fluid_dt > 0.0, "fluid_dt", fluid_dt, "must be positive and finite [s]");
  require(std::isfinite(dem_dt) && dem_dt > 0.0, "dem_dt", dem_dt, "must be positive and finite [s]");
  return static_cast<int>(std::ceil(fluid_dt / dem_dt)) + 1;
}

}  // namespace mrfluid
