// An axis-aligned simulation box, periodic along any subset of its axes.
//
// Positions are wrapped into [lower, upper) along periodic axes; pair displacements use the
// minimum-image convention, which is exact as long as every interaction range is at most half
// the box length along each periodic axis (checked by the users of a range, e.g. the cell list).
//
// The minimum image has one implementation, detail::image_fold below: periodic_box::minimum_image
// calls it, and so do the hot loops (neighbour search, pair driver, dipole system) through
// detail::image_folder, a by-value copy of the box's constants that a loop keeps in registers.
// It tests the whole displacement at once (|d| <= L/2 on every axis: d as it is) and otherwise
// folds the whole vector with an inline round-to-nearest: one branch, no library call
// (docs/performance.md has the measurements that chose it).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"

namespace mrfluid {

namespace detail {

/// The minimum-image fold of one box: b - a folded to the nearest image along periodic axes.
/// d - L round(d (1/L)) on the whole vector, with L = 1/L = 0 and L/2 = inf along non-periodic
/// axes. For a displacement within an ulp of an odd multiple of L/2, d (1/L) and d / L may round
/// to different images of the same length (pair lists never hold such pairs: cutoffs are at most
/// L/2).
template <int Dim, class Real>
struct image_fold {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  vector half = vector::Constant(std::numeric_limits<Real>::infinity());
  vector length = vector::Zero();
  vector inv_length = vector::Zero();

  image_fold() = default;
  image_fold(const vector& box_length, const std::array<bool, Dim>& periodic) {
    for (int k = 0; k < Dim; ++k) {
      if (!periodic[static_cast<std::size_t>(k)]) continue;
      half[k] = Real(0.5) * box_length[k];
      length[k] = box_length[k];
      inv_length[k] = Real(1) / box_length[k];
    }
  }

  MRFLUID_ALWAYS_INLINE vector operator()(const vector& a, const vector& b) const noexcept {
    const vector d = b - a;
    if ((d.array().abs() <= half.array()).all()) [[likely]]
      return d;
    return d - length.cwiseProduct(round_nearest(d.cwiseProduct(inv_length)));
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
};

}  // namespace detail

template <int Dim, class Real = double>
class periodic_box {
 public:
  static_assert(Dim == 2 || Dim == 3, "periodic_box: dimension must be 2 or 3");
  using vector = Eigen::Matrix<Real, Dim, 1>;
  static constexpr int dimension = Dim;

  periodic_box(const vector& lower, const vector& upper, std::array<bool, Dim> periodic)
      : lower_(lower), upper_(upper), length_(upper - lower), periodic_(periodic) {
    for (int a = 0; a < Dim; ++a) {
      require(length_[a] > Real(0), axis_name(a), length_[a], "box length must be positive");
    }
    fold_ = detail::image_fold<Dim, Real>(length_, periodic_);
  }

  [[nodiscard]] const vector& lower() const noexcept { return lower_; }
  [[nodiscard]] const vector& upper() const noexcept { return upper_; }
  [[nodiscard]] const vector& length() const noexcept { return length_; }
  [[nodiscard]] bool periodic(int axis) const noexcept { return periodic_[static_cast<std::size_t>(axis)]; }
  [[nodiscard]] const std::array<bool, Dim>& periodic_axes() const noexcept { return periodic_; }
  [[nodiscard]] Real volume() const noexcept { return length_.prod(); }

  /// Displacement b - a, folded to the nearest image along periodic axes (detail::image_fold).
  [[nodiscard]] vector minimum_image(const vector& a, const vector& b) const noexcept { return fold_(a, b); }
  /// The minimum-image fold itself, for loops that keep a copy (detail::image_folder).
  [[nodiscard]] const detail::image_fold<Dim, Real>& image_fold() const noexcept { return fold_; }

  /// The position folded into the box along periodic axes (other axes unchanged).
  [[nodiscard]] vector wrap(vector x) const noexcept {
    for (int k = 0; k < Dim; ++k) {
      if (periodic_[static_cast<std::size_t>(k)]) {
        x[k] -= length_[k] * std::floor((x[k] - lower_[k]) / length_[k]);
        if (x[k] >= upper_[k]) x[k] = lower_[k];  // guards the round-off case x == upper
      }
    }
    return x;
  }

  [[nodiscard]] bool contains(const vector& x) const noexcept {
    for (int k = 0; k < Dim; ++k) {
      if (!(x[k] >= lower_[k] && x[k] <= upper_[k])) return false;
    }
    return true;
  }

 private:
  static constexpr const char* axis_name(int a) {
    return a == 0 ? "box.length.x" : a == 1 ? "box.length.y" : "box.length.z";
  }
  vector lower_, upper_, length_;
  std::array<bool, Dim> periodic_;
  detail::image_fold<Dim, Real> fold_{};
};

namespace detail {

/// What the hot loops keep of a box: its minimum-image fold by value (no reload through the box
/// inside the loop) and a wrap that calls the box's only for coordinates outside it.
template <int Dim, class Real>
class image_folder {
 public:
  using vector = Eigen::Matrix<Real, Dim, 1>;
  explicit image_folder(const periodic_box<Dim, Real>& box) : box_(&box), fold_(box.image_fold()) {
    for (int k = 0; k < Dim; ++k) periodic_[static_cast<std::size_t>(k)] = box.periodic(k);
  }

  /// == box.minimum_image(a, b)
  MRFLUID_ALWAYS_INLINE vector minimum_image(const vector& a, const vector& b) const noexcept {
    return fold_(a, b);
  }

  /// == box.wrap(x)
  MRFLUID_ALWAYS_INLINE vector wrap(const vector& x) const noexcept {
    for (int k = 0; k < Dim; ++k) {
      if (periodic_[static_cast<std::size_t>(k)] && !(x[k] >= box_->lower()[k] && x[k] < box_->upper()[k]))
          [[unlikely]] {
        return box_->wrap(x);
      }
    }
    return x;
  }

 private:
  const periodic_box<Dim, Real>* box_;
  detail::image_fold<Dim, Real> fold_;
  std::array<bool, Dim> periodic_{};
};

}  // namespace detail
}  // namespace mrfluid
