// Deprecated forwarding header: stokes_drag moved to mrfluid/hydrodynamics/stokes_drag.hpp (0.2,
// so that the overdamped integrator and the coupled stepper both reach it without a folder cycle).
// Include that instead; this header will be removed in a later release.
#pragma once

#include "mrfluid/hydrodynamics/stokes_drag.hpp"
