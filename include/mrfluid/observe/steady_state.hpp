// Steady-state detection from a kinetic-energy history (seed Sec. 6.1: "a small (near zero)
// value of the total kinetic energy indicates that a steady state is reached").
//
// Criterion (stated, one of many possible): with KE_max the largest kinetic energy recorded so
// far, the system is steady at time t_s when KE(t) <= threshold * KE_max for every sample from
// t_s on, and this has held for at least `window` seconds (and for at least `window_fraction`
// of t_s, so slow late merges are not cut off early). The response time is t_s: the last time
// the kinetic energy crossed threshold * KE_max downwards.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

template <class Real = double>
class steady_state_detector {
 public:
  struct params {
    Real threshold = Real(0.01);        ///< fraction of the peak kinetic energy counted as "near zero"
    Real window = Real(5e-3);           ///< minimum time the criterion must hold [s]
    Real window_fraction = Real(0.25);  ///< ... and at least this fraction of the response time
  };

  steady_state_detector() = default;
  explicit steady_state_detector(const params& p) : prm_(p) {
    require(p.threshold > Real(0) && p.threshold < Real(1), "steady_state.threshold", p.threshold,
            "must lie in (0, 1)");
    require(p.window > Real(0), "steady_state.window", p.window, "must be positive");
    require(p.window_fraction >= Real(0), "steady_state.window_fraction", p.window_fraction, "must be >= 0");
  }

  /// Records one sample; returns steady().
  bool add(Real t, Real kinetic_energy) {
    peak_ = std::max(peak_, kinetic_energy);
    const bool low = kinetic_energy <= prm_.threshold * peak_;
    if (!low) {
      below_since_ = std::numeric_limits<Real>::quiet_NaN();
    } else if (std::isnan(below_since_)) {
      below_since_ = t;
    }
    last_ = t;
    return steady();
  }

  [[nodiscard]] bool steady() const noexcept {
    if (std::isnan(below_since_)) return false;
    const Real held = last_ - below_since_;
    return held >= prm_.window && held >= prm_.window_fraction * below_since_;
  }
  /// t_s (NaN while the kinetic energy is above the threshold).
  [[nodiscard]] Real response_time() const noexcept { return below_since_; }
  [[nodiscard]] Real peak() const noexcept { return peak_; }
  [[nodiscard]] const params& parameters() const noexcept { return prm_; }

 private:
  params prm_{};
  Real peak_ = 0;
  Real below_since_ = std::numeric_limits<Real>::quiet_NaN();
  Real last_ = 0;
};

}  // namespace mrfluid
