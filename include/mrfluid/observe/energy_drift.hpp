// Drift of a conserved quantity from its history: the least-squares slope of E(t) times the span
// of the record, relative to the first sample, |dE/dt| (t_last - t_first) / |E_0|. An oscillation
// about a constant (the O(dt^2) energy wiggle of a symplectic scheme) averages out of the slope;
// a systematic trend does not. Online: co-moments of t and E - E_0 updated per sample (Welford),
// so it stores nothing and loses no digits to the large constant E_0.
#pragma once

#include <cmath>
#include <cstddef>

namespace mrfluid {

class energy_drift {
 public:
  /// Records E at time t (times in increasing order).
  void add(double t, double e) {
    if (n_ == 0) t0_ = t, e0_ = e;
    ++n_;
    const double x = t - t0_, y = e - e0_;
    const double dx = x - mean_x_;
    mean_x_ += dx / static_cast<double>(n_);
    mean_y_ += (y - mean_y_) / static_cast<double>(n_);
    sxy_ += dx * (y - mean_y_);
    sxx_ += dx * (x - mean_x_);
    last_ = x;
  }

  [[nodiscard]] std::size_t samples() const noexcept { return n_; }
  /// dE/dt of the least-squares line (0 with fewer than two distinct times).
  [[nodiscard]] double slope() const noexcept { return sxx_ > 0 ? sxy_ / sxx_ : 0.0; }
  /// |slope| (t_last - t_first) / |E_0|.
  [[nodiscard]] double relative() const noexcept { return std::abs(slope() * last_ / e0_); }

 private:
  std::size_t n_ = 0;
  double t0_ = 0, e0_ = 0, last_ = 0;
  double mean_x_ = 0, mean_y_ = 0, sxy_ = 0, sxx_ = 0;
};

}  // namespace mrfluid
