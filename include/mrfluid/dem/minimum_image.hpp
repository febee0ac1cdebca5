// Fast paths of periodic_box::minimum_image and periodic_box::wrap for the hot loops of the
// neighbour search, the pair driver and the integrators. They return bit-for-bit the same values
// as the box's own functions, but only call nearbyint / floor for the rare coordinates that
// actually need folding (portable x86-64 code has no rounding instruction, so those are library
// calls).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "mrfluid/config.hpp"
#include "mrfluid/core/box.hpp"

namespace mrfluid::detail {

template <int Dim, class Real>
class image_folder {
 public:
  using vector = Eigen::Matrix<Real, Dim, 1>;
  explicit image_folder(const periodic_box<Dim, Real>& box) : box_(&box) {
    for (int k = 0; k < Dim; ++k) {
      periodic_[k] = box.periodic(k);
      // |d| <= L/2 folds to itself (nearbyint(d / L) = 0); beyond it defer to the box's formula
      half_[k] = periodic_[k] ? Real(0.5) * box.length()[k] : std::numeric_limits<Real>::infinity();
    }
  }

  /// == box.minimum_image(a, b)
  MRFLUID_ALWAYS_INLINE vector minimum_image(const vector& a, const vector& b) const noexcept {
    vector d = b - a;
    for (int k = 0; k < Dim; ++k) {
      if (!(std::abs(d[k]) <= half_[k])) [[unlikely]] {
        if (periodic_[k]) d[k] -= box_->length()[k] * std::nearbyint(d[k] / box_->length()[k]);
      }
    }
    return d;
  }

  /// == box.wrap(x)
  MRFLUID_ALWAYS_INLINE vector wrap(const vector& x) const noexcept {
    for (int k = 0; k < Dim; ++k) {
      if (periodic_[k] && !(x[k] >= box_->lower()[k] && x[k] < box_->upper()[k])) [[unlikely]] {
        return box_->wrap(x);
      }
    }
    return x;
  }

 private:
  const periodic_box<Dim, Real>* box_;
  std::array<bool, Dim> periodic_{};
  std::array<Real, Dim> half_{};
};

}  // namespace mrfluid::detail
