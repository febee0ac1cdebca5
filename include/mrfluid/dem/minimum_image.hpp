// Fast paths of periodic_box::minimum_image and periodic_box::wrap for the hot loops of the
// neighbour search, the pair driver and the integrators. They return bit-for-bit the same values
// as the box's own functions, but only call nearbyint / floor for the rare coordinates that
// actually need folding (portable x86-64 code has no rounding instruction, so those are library
// calls). minimum_image_vector (the pair driver's) tests and folds the whole vector at once, with
// an inline round-to-nearest: one branch, no library call, no per-component store (the
// store-forwarding stall of the element writes); the same values except at exact half-box ties.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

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
      length_[k] = periodic_[k] ? box.length()[k] : Real(0);
      inv_length_[k] = periodic_[k] ? Real(1) / box.length()[k] : Real(0);
      half_v_[k] = half_[k];
    }
  }

  /// == box.minimum_image(a, b) for every displacement not within an ulp of an odd multiple of
  /// L/2 (there d (1/L) and d / L may round to different images of the same length; pair lists
  /// never hold such pairs, cutoffs are at most L/2). One test on the whole vector (|d| <= L/2 on
  /// every axis, inf along non-periodic ones: d as it is); otherwise d - L round(d (1/L)) on the
  /// whole vector, L = 1/L = 0 along non-periodic axes. The pair driver's: on the LAMMPS scene of
  /// bench/magnetic.cpp (L = 6.9 r_c: many pairs cross an edge) the fixed-dipole force
  /// pass is ~1.1x faster than with minimum_image above; always folding (no test) costs ~5 %
  /// in large boxes, and the division d / L instead of d (1/L) costs more than it saves.
  MRFLUID_ALWAYS_INLINE vector minimum_image_vector(const vector& a, const vector& b) const noexcept {
    const vector d = b - a;
    if ((d.array().abs() <= half_v_.array()).all()) [[likely]]
      return d;
    return d - length_.cwiseProduct(round_nearest(d.cwiseProduct(inv_length_)));
  }

  /// Round to nearest, ties to even (== std::nearbyint in the default rounding mode) for
  /// |v| < 2^51: adding and subtracting 1.5 * 2^52 leaves the rounded value (kept by the compiler
  /// without -ffast-math).
  static MRFLUID_ALWAYS_INLINE vector round_nearest(const vector& v) noexcept {
    if constexpr (std::is_same_v<Real, double>) {
      const vector c = vector::Constant(6755399441055744.0);  // 1.5 * 2^52
      return (v + c) - c;
    } else {
      return v.unaryExpr([](Real t) { return std::nearbyint(t); });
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
  vector half_v_ = vector::Zero();
  vector length_ = vector::Zero(), inv_length_ = vector::Zero();  // 0 along non-periodic axes
};

}  // namespace mrfluid::detail
