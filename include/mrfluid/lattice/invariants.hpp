// Lattice invariants, written once and checked exactly.
//
// Each check takes the velocity set, the weights and c_s^2 as values, so a test can hand it a
// deliberately wrong weight set and see it fail. With T = mrfluid::exact_rational the checks are
// exact (no round-off tolerance); with T = double they take a tolerance.
//   weights_sum_to_one     sum_i w_i = 1
//   odd_moments_vanish     sum_i w_i c_ia = 0 and sum_i w_i c_ia c_ib c_ig = 0
//   second_moment_isotropic  sum_i w_i c_ia c_ib = cs^2 delta_ab
//   fourth_moment_isotropic  sum_i w_i c_ia c_ib c_ig c_id = cs^4 (d_ab d_gd + d_ag d_bd + d_ad d_bg)
//   opposites_are_correct  c[opposite[i]] = -c[i], opposite is an involution, c[0] = 0
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "mrfluid/concepts/lattice.hpp"

namespace mrfluid {

/// A tiny constexpr rational number (64-bit, always reduced), enough for lattice moment sums.
class exact_rational {
 public:
  constexpr exact_rational(std::int64_t n = 0) noexcept : num_(n), den_(1) {}  // NOLINT: implicit by design
  constexpr exact_rational(std::int64_t n, std::int64_t d) noexcept : num_(n), den_(d) { normalize(); }
  [[nodiscard]] constexpr std::int64_t num() const noexcept { return num_; }
  [[nodiscard]] constexpr std::int64_t den() const noexcept { return den_; }
  // Sums over a common denominator lcm(b, d), so denominators stay small in long moment sums.
  friend constexpr exact_rational operator+(exact_rational a, exact_rational b) noexcept {
    const std::int64_t l = a.den_ / gcd(a.den_, b.den_) * b.den_;
    return {a.num_ * (l / a.den_) + b.num_ * (l / b.den_), l};
  }
  friend constexpr exact_rational operator-(exact_rational a, exact_rational b) noexcept {
    return a + exact_rational(-b.num_, b.den_);
  }
  friend constexpr exact_rational operator*(exact_rational a, exact_rational b) noexcept {
    return {a.num_ * b.num_, a.den_ * b.den_};
  }
  friend constexpr exact_rational operator/(exact_rational a, exact_rational b) noexcept {
    return {a.num_ * b.den_, a.den_ * b.num_};
  }
  friend constexpr bool operator==(exact_rational a, exact_rational b) noexcept = default;
  friend constexpr bool operator<=(exact_rational a, exact_rational b) noexcept {
    return a.num_ * b.den_ <= b.num_ * a.den_;
  }

 private:
  static constexpr std::int64_t gcd(std::int64_t a, std::int64_t b) noexcept {
    if (a < 0) a = -a;
    if (b < 0) b = -b;
    while (b != 0) {
      const std::int64_t t = a % b;
      a = b;
      b = t;
    }
    return a;
  }
  constexpr void normalize() noexcept {
    if (den_ < 0) {
      num_ = -num_;
      den_ = -den_;
    }
    const std::int64_t g = gcd(num_, den_);
    if (g > 1) {
      num_ /= g;
      den_ /= g;
    }
  }
  std::int64_t num_, den_;
};

namespace lattice_invariants {

template <class T>
constexpr bool close(const T& a, const T& b, const T& tol) noexcept {
  return (a - b <= tol) && (b - a <= tol);
}

template <class T, std::size_t Q>
constexpr bool weights_sum_to_one(const std::array<T, Q>& w, const T& tol = T(0)) noexcept {
  T s(0);
  for (const T& wi : w) s = s + wi;
  bool positive = true;
  for (const T& wi : w) positive = positive && !(wi <= T(0));
  return positive && close(s, T(1), tol);
}

template <class T, std::size_t Q, std::size_t D>
constexpr bool odd_moments_vanish(const std::array<std::array<int, D>, Q>& c, const std::array<T, Q>& w,
                                  const T& tol = T(0)) noexcept {
  for (std::size_t a = 0; a < D; ++a) {
    T m1(0);
    for (std::size_t i = 0; i < Q; ++i) m1 = m1 + w[i] * T(c[i][a]);
    if (!close(m1, T(0), tol)) return false;
    for (std::size_t b = 0; b < D; ++b) {
      for (std::size_t g = 0; g < D; ++g) {
        T m3(0);
        for (std::size_t i = 0; i < Q; ++i) m3 = m3 + w[i] * T(c[i][a] * c[i][b] * c[i][g]);
        if (!close(m3, T(0), tol)) return false;
      }
    }
  }
  return true;
}

template <class T, std::size_t Q, std::size_t D>
constexpr bool second_moment_isotropic(const std::array<std::array<int, D>, Q>& c, const std::array<T, Q>& w,
                                       const T& cs2, const T& tol = T(0)) noexcept {
  for (std::size_t a = 0; a < D; ++a) {
    for (std::size_t b = 0; b < D; ++b) {
      T m(0);
      for (std::size_t i = 0; i < Q; ++i) m = m + w[i] * T(c[i][a] * c[i][b]);
      if (!close(m, a == b ? cs2 : T(0), tol)) return false;
    }
  }
  return true;
}

template <class T, std::size_t Q, std::size_t D>
constexpr bool fourth_moment_isotropic(const std::array<std::array<int, D>, Q>& c, const std::array<T, Q>& w,
                                       const T& cs2, const T& tol = T(0)) noexcept {
  auto delta = [](std::size_t x, std::size_t y) { return x == y ? 1 : 0; };
  for (std::size_t a = 0; a < D; ++a)
    for (std::size_t b = 0; b < D; ++b)
      for (std::size_t g = 0; g < D; ++g)
        for (std::size_t e = 0; e < D; ++e) {
          T m(0);
          for (std::size_t i = 0; i < Q; ++i) m = m + w[i] * T(c[i][a] * c[i][b] * c[i][g] * c[i][e]);
          const int k = delta(a, b) * delta(g, e) + delta(a, g) * delta(b, e) + delta(a, e) * delta(b, g);
          if (!close(m, cs2 * cs2 * T(k), tol)) return false;
        }
  return true;
}

template <std::size_t Q, std::size_t D>
constexpr bool opposites_are_correct(const std::array<std::array<int, D>, Q>& c,
                                     const std::array<int, Q>& opposite) noexcept {
  for (std::size_t a = 0; a < D; ++a)
    if (c[0][a] != 0) return false;
  for (std::size_t i = 0; i < Q; ++i) {
    const int o = opposite[i];
    if (o < 0 || static_cast<std::size_t>(o) >= Q) return false;
    const auto so = static_cast<std::size_t>(o);
    if (opposite[so] != static_cast<int>(i)) return false;
    for (std::size_t a = 0; a < D; ++a)
      if (c[so][a] != -c[i][a]) return false;
  }
  return true;
}

/// All invariants of a descriptor, exact (rational arithmetic).
template <class L>
constexpr bool hold() noexcept {
  using R = exact_rational;
  return weights_sum_to_one(L::template w<R>) && odd_moments_vanish(L::c, L::template w<R>) &&
         second_moment_isotropic(L::c, L::template w<R>, L::template cs2<R>) &&
         fourth_moment_isotropic(L::c, L::template w<R>, L::template cs2<R>) &&
         opposites_are_correct(L::c, L::opposite);
}

}  // namespace lattice_invariants
}  // namespace mrfluid
