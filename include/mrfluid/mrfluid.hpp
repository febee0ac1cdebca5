// Umbrella header: includes every public part of mrfluid.
#pragma once

#include "mrfluid/config.hpp"
#include "mrfluid/version.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/box.hpp"
#include "mrfluid/core/units.hpp"
#include "mrfluid/io/vtk.hpp"
#include "mrfluid/dem/particles.hpp"
#include "mrfluid/dem/cell_list.hpp"
#include "mrfluid/dem/pair_loop.hpp"
#include "mrfluid/coupling/solid_fraction.hpp"
#include "mrfluid/coupling/subcycling.hpp"
#include "mrfluid/coupling/coupling_units.hpp"
