// A pair of particle indices, i < j: the unit a neighbour search hands to the pair evaluators
// (contact, magnetic). The displacement is always recomputed with periodic_box::minimum_image,
// so a pair list stays valid while particles move within a Verlet skin.
#pragma once

#include <cstdint>

namespace mrfluid {

struct index_pair {
  std::uint32_t i;
  std::uint32_t j;
  friend constexpr bool operator==(const index_pair&, const index_pair&) = default;
  friend constexpr auto operator<=>(const index_pair&, const index_pair&) = default;
};

}  // namespace mrfluid
