// An axis-aligned simulation box, periodic along any subset of its axes.
//
// Positions are wrapped into [lower, upper) along periodic axes; pair displacements use the
// minimum-image convention, which is exact as long as every interaction range is at most half
// the box length along each periodic axis (checked by the users of a range, e.g. the cell list).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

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
  }

  [[nodiscard]] const vector& lower() const noexcept { return lower_; }
  [[nodiscard]] const vector& upper() const noexcept { return upper_; }
  [[nodiscard]] const vector& length() const noexcept { return length_; }
  [[nodiscard]] bool periodic(int axis) const noexcept { return periodic_[static_cast<std::size_t>(axis)]; }
  [[nodiscard]] const std::array<bool, Dim>& periodic_axes() const noexcept { return periodic_; }
  [[nodiscard]] Real volume() const noexcept { return length_.prod(); }

  /// Displacement b - a, folded to the nearest image along periodic axes.
  [[nodiscard]] vector minimum_image(const vector& a, const vector& b) const noexcept {
    vector d = b - a;
    for (int k = 0; k < Dim; ++k) {
      if (periodic_[static_cast<std::size_t>(k)]) d[k] -= length_[k] * std::nearbyint(d[k] / length_[k]);
    }
    return d;
  }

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
};

}  // namespace mrfluid
