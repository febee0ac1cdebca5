// Overflow-checked size arithmetic and allocation limits.
//
// Every count the library allocates from is a product of user extents (lattice nodes, cell-list
// cells, VTK points). checked_product() refuses a product that does not fit std::size_t, and
// require_allocation() refuses an allocation larger than the machine's physical memory, both
// with invalid_parameter naming the user's extent, before anything is allocated: an overflow never
// wraps to a small count (and a buffer overrun), and a huge request never reaches bad_alloc or the
// OOM killer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "mrfluid/core/errors.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace mrfluid {

namespace detail {
template <class T, std::size_t N>
std::string extent_text(const std::array<T, N>& e) {
  std::string s = "(";
  for (std::size_t a = 0; a < N; ++a) s += (a ? ", " : "") + to_text(e[a]);
  return s + ")";
}
}  // namespace detail

/// a * b, or invalid_parameter naming `name` (with `value`) when the product overflows size_t.
template <class V>
[[nodiscard]] std::size_t checked_multiply(std::size_t a, std::size_t b, std::string_view name,
                                           const V& value) {
  if (b != 0 && a > std::numeric_limits<std::size_t>::max() / b)
    throw_invalid(name, value,
                  "the size " + detail::to_text(a) + " x " + detail::to_text(b) +
                      " overflows std::size_t (the count is too large for this machine)");
  return a * b;
}

/// The product of the extents, or invalid_parameter naming `name` when it overflows size_t.
template <class T, std::size_t N>
[[nodiscard]] std::size_t checked_product(const std::array<T, N>& extent, std::string_view name) {
  std::size_t p = 1;
  for (std::size_t a = 0; a < N; ++a) {
    require(extent[a] >= T(0), name, detail::extent_text(extent), "extents must not be negative");
    p = checked_multiply(p, static_cast<std::size_t>(extent[a]), name, detail::extent_text(extent));
  }
  return p;
}

/// Physical memory of this machine in bytes (0 when unknown).
[[nodiscard]] inline std::uint64_t physical_memory_bytes() noexcept {
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
#endif
  return 0;
}

/// The largest single allocation the library makes: the machine's physical memory (or, where
/// that is unknown, half the address space).
[[nodiscard]] inline std::uint64_t max_allocation_bytes() noexcept {
  const std::uint64_t mem = physical_memory_bytes();
  return mem != 0 ? mem : std::uint64_t(std::numeric_limits<std::size_t>::max() / 2);
}

/// Bytes for `count` elements of `element_bytes` each; refuses (invalid_parameter naming `name`,
/// its `value` and the bytes needed) a size that overflows or exceeds max_allocation_bytes().
template <class V>
std::size_t require_allocation(std::size_t count, std::size_t element_bytes, std::string_view name,
                               const V& value) {
  const std::size_t bytes = checked_multiply(count, element_bytes, name, value);
  const std::uint64_t limit = max_allocation_bytes();
  if (static_cast<std::uint64_t>(bytes) > limit)
    throw_invalid(name, value,
                  "needs " + detail::to_text(bytes) + " bytes (" +
                      detail::to_text(double(bytes) / 1073741824.0) +
                      " GiB), more than this machine's memory (" + detail::to_text(limit) + " bytes)");
  return bytes;
}

}  // namespace mrfluid
