// Population storage: structure of arrays, one padded array per direction in one aligned buffer.
//
// Array i starts at data + lead + i * stride. stride = nodes rounded up to a whole cache line plus
// `pad_lines` cache lines: with power-of-two node counts the Q (or 2Q) population streams would
// otherwise start at the same offset modulo 4 KiB and evict each other from the same cache sets.
// `lead` (one cache line before array 0) and the padding after every array make the addresses
// array(i) - 1 and array(i) + nodes valid, which the streaming kernels use for shifted pointers.
// The buffer is allocated once, at construction: nothing allocates during a time step.
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/sizes.hpp"

namespace mrfluid {

template <class Real>
class population_storage {
 public:
  static constexpr std::size_t cache_line = 64;
  static constexpr std::size_t per_line = cache_line / sizeof(Real);

  population_storage() = default;
  population_storage(std::size_t q, std::size_t nodes, std::size_t pad_lines = 3) : q_(q), nodes_(nodes) {
    require(nodes > 0, "nodes", nodes, "a population array needs at least one node");
    require(pad_lines > 0 && pad_lines < 1024, "pad_lines", pad_lines, "must lie in [1, 1024)");
    // every size below is overflow-checked: a wrapped stride would make a small buffer
    require(nodes <= std::numeric_limits<std::size_t>::max() / 2 - 1024 * per_line, "nodes", nodes,
            "too many nodes for one population array");
    stride_ = round_up(nodes) + pad_lines * per_line;
    size_ = checked_multiply(q_, stride_, "nodes", nodes);
    require(size_ <= std::numeric_limits<std::size_t>::max() - 2 * per_line, "nodes", nodes,
            "too many nodes");
    size_ += lead() + per_line;
    (void)require_allocation(size_, sizeof(Real), "nodes", nodes);
    data_.reset(static_cast<Real*>(::operator new[](size_ * sizeof(Real), std::align_val_t{cache_line})));
    std::fill(data_.get(), data_.get() + size_, Real(0));
  }

  [[nodiscard]] Real* operator[](std::size_t i) noexcept { return data_.get() + lead() + i * stride_; }
  [[nodiscard]] const Real* operator[](std::size_t i) const noexcept {
    return data_.get() + lead() + i * stride_;
  }
  [[nodiscard]] std::size_t directions() const noexcept { return q_; }
  [[nodiscard]] std::size_t nodes() const noexcept { return nodes_; }
  [[nodiscard]] std::size_t stride() const noexcept { return stride_; }
  [[nodiscard]] std::size_t bytes() const noexcept { return size_ * sizeof(Real); }

 private:
  static constexpr std::size_t lead() noexcept { return per_line; }
  static constexpr std::size_t round_up(std::size_t n) noexcept {
    return (n + per_line - 1) / per_line * per_line;
  }
  struct aligned_delete {
    void operator()(Real* p) const noexcept { ::operator delete[](p, std::align_val_t{cache_line}); }
  };
  std::size_t q_ = 0, nodes_ = 0, stride_ = 0, size_ = 0;
  std::unique_ptr<Real[], aligned_delete> data_;
};

}  // namespace mrfluid
