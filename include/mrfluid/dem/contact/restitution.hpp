// Restitution coefficient -> damping ratio, shared by the damped contact laws.
//
// A linear oscillator m x'' + c x' + k x = 0 with damping ratio ζ = c / (2 sqrt(k m)) < 1 that
// starts at x = 0 with speed v0 leaves it after half a damped period with speed e v0,
//     e = exp(-π ζ / sqrt(1 - ζ²))   <=>   ζ = -ln e / sqrt(π² + ln² e).
// linear_spring_dashpot uses it exactly; hertz uses it for the Tsuji damping, where it holds
// approximately (dem/contact/hertz.hpp).
#pragma once

#include <cmath>
#include <numbers>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

/// ζ = -ln e / sqrt(π² + ln² e) for a restitution coefficient e in (0, 1]; anything else is
/// refused (invalid_parameter naming `name`).
template <class Real>
[[nodiscard]] Real damping_ratio_for_restitution(Real e, const char* name = "restitution") {
  require(e > Real(0) && e <= Real(1), name, e, "must lie in (0, 1]");
  constexpr Real pi = std::numbers::pi_v<Real>;
  const Real l = std::log(e);
  return -l / std::sqrt(pi * pi + l * l);
}

}  // namespace mrfluid
