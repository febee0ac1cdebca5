// Steady state of any observed signal that settles to a plateau (a wall stress against strain, a
// mean velocity against time), where the kinetic-energy criterion (observe/steady_state.hpp) does
// not apply because the signal does not decay to zero.
//
// Criterion (stated): the samples (x, value) are averaged in consecutive blocks of width `block`
// in x (x from the first sample). The signal is steady from the start of block k when the means
// of blocks k .. k + blocks - 1 all lie within tolerance x |their mean| of their mean. From then on
// the plateau value is the mean of every closed block since block k, and its scatter the largest
// relative deviation of those block means from it. Steadiness is latched: a later excursion shows
// in spread(), not by un-detecting. holds() says whether the plateau still holds: steady, and no
// block mean since has left the plateau value by more than twice the tolerance. (The detection lets
// each of its blocks lie within the tolerance of their mean, so two windows that both pass can
// differ by up to twice that; a block beyond it belongs to no plateau the criterion accepts.) A
// signal that settled and then moved on, such as a stress that rests at one level and then climbs,
// is steady() but does not hold().
//
//   plateau_detector<> d({0.5, 4, 0.05});  // blocks of 0.5 strain, 4 of them within 5 %
//   while (...) { s.step(); d.add(s.time() * gamma_dot, plate_shear_stress(s).total()); }
//   if (d.steady()) std::printf("%g Pa from strain %g\n", d.mean(), d.steady_from());
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "mrfluid/core/errors.hpp"

namespace mrfluid {

template <class Real = double>
class plateau_detector {
 public:
  struct params {
    Real block = Real(0.5);       ///< block width in the sample coordinate x (e.g. strain)
    int blocks = 4;               ///< consecutive blocks that must agree
    Real tolerance = Real(0.05);  ///< relative agreement of their means
  };

  plateau_detector() = default;
  explicit plateau_detector(const params& p) : prm_(p) {
    require(std::isfinite(p.block) && p.block > Real(0), "plateau.block", p.block, "must be positive");
    require(p.blocks >= 2, "plateau.blocks", p.blocks, "must be at least 2 (one block cannot disagree)");
    require(std::isfinite(p.tolerance) && p.tolerance > Real(0), "plateau.tolerance", p.tolerance,
            "must be positive");
  }

  /// Records one sample; x must not decrease. Returns steady().
  bool add(Real x, Real value) {
    require(std::isfinite(x) && std::isfinite(value), "plateau sample", std::isfinite(x) ? value : x,
            "must be finite");
    if (count_ == 0 && means_.empty()) x0_ = x;
    require(x >= last_x_, "plateau sample x", x, "must not decrease");
    last_x_ = x;
    const auto index = static_cast<std::size_t>(std::floor((x - x0_) / prm_.block));
    if (index != block_ && count_ > 0) close_block();
    block_ = index;
    sum_ += value;
    ++count_;
    return steady();
  }

  [[nodiscard]] bool steady() const noexcept { return first_ != none; }
  /// x at the start of the plateau (NaN before it is found).
  [[nodiscard]] Real steady_from() const noexcept {
    return steady() ? x0_ + static_cast<Real>(starts_[first_]) * prm_.block : nan();
  }
  /// The plateau value: the mean of the closed blocks since steady_from() (NaN before).
  [[nodiscard]] Real mean() const noexcept {
    if (!steady()) return nan();
    Real s = 0;
    for (std::size_t k = first_; k < means_.size(); ++k) s += means_[k];
    return s / static_cast<Real>(means_.size() - first_);
  }
  /// The largest relative deviation of a plateau block mean from mean() (NaN before).
  [[nodiscard]] Real spread() const noexcept {
    if (!steady()) return nan();
    const Real m = mean();
    Real d = 0;
    for (std::size_t k = first_; k < means_.size(); ++k) d = std::max(d, std::abs(means_[k] - m));
    return d / std::abs(m);
  }
  /// steady() and spread() <= 2 tolerance: the plateau found still describes every block since.
  [[nodiscard]] bool holds() const noexcept { return steady() && spread() <= Real(2) * prm_.tolerance; }
  /// The means of the closed blocks, in order.
  [[nodiscard]] const std::vector<Real>& block_means() const noexcept { return means_; }
  [[nodiscard]] const params& parameters() const noexcept { return prm_; }

 private:
  static constexpr std::size_t none = std::numeric_limits<std::size_t>::max();
  static constexpr Real nan() noexcept { return std::numeric_limits<Real>::quiet_NaN(); }

  void close_block() {
    means_.push_back(sum_ / static_cast<Real>(count_));
    starts_.push_back(block_);
    sum_ = 0;
    count_ = 0;
    const auto n = static_cast<std::size_t>(prm_.blocks);
    if (steady() || means_.size() < n) return;
    const std::size_t k = means_.size() - n;
    Real m = 0;
    for (std::size_t i = k; i < means_.size(); ++i) m += means_[i];
    m /= static_cast<Real>(n);
    bool agree = true;
    for (std::size_t i = k; i < means_.size(); ++i)
      agree = agree && std::abs(means_[i] - m) <= prm_.tolerance * std::abs(m);
    if (agree) first_ = k;
  }

  params prm_{};
  Real x0_ = 0, last_x_ = -std::numeric_limits<Real>::infinity(), sum_ = 0;
  std::size_t count_ = 0, block_ = 0, first_ = none;
  std::vector<Real> means_;
  std::vector<std::size_t> starts_;  // block index of each closed block (empty blocks are skipped)
};

}  // namespace mrfluid
