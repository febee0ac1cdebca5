// Umbrella header: includes every public part of mrfluid.
#pragma once

#include "mrfluid/config.hpp"
#include "mrfluid/version.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/box.hpp"
