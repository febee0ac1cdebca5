// FNV-1a, the 64-bit checksum of checkpoint and table files: a file that was modified (one
// byte changed, truncated, extended) after it was written is refused when read.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mrfluid::detail {

struct fnv1a {
  std::uint64_t hash = 1469598103934665603ull;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) hash = (hash ^ p[k]) * 1099511628211ull;
  }
};

}  // namespace mrfluid::detail
