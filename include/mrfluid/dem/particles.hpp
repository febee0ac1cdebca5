// Deprecated forwarding header: particle_set moved to mrfluid/core/particles.hpp (0.2, so that the
// integrators and the concepts need nothing from dem/). Include that instead; this header will be
// removed in a later release.
#pragma once

#include "mrfluid/core/particles.hpp"
