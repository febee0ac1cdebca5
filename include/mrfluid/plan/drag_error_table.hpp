// The measured drag error of the PSM variants, as data for the scene planner: the worst relative
// error of F/(mu U) against Sangani & Acrivos (1982) over square cylinder arrays at solid
// fractions 0.05, 0.1 and 0.2, per variant, cylinder radius R (lattice units) and tau. The values
// are those of the tables in docs/coupling.md (tests/validation/psm/test_psm_drag_sweep.cpp and
// the psm<trt> drag table), after the body-force fix of issue 10.
//
// Lookup: linear in tau between tabulated points; R >= 8 uses the R = 8 row, 3 <= R < 8 the larger
// of the R = 3 and R = 8 rows (the error does not always fall with R), R < 3 and tau outside the
// tabulated range are not validated and return +infinity.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <string_view>

namespace mrfluid {

/// The PSM variants the planner chooses between (psm<FluidCollision, Weighting, SolidOperator>).
enum class psm_variant {
  bgk_seed,           ///< psm<bgk, noble_torczynski, noble_torczynski>: the seed's pair
  bgk_superposition,  ///< psm<bgk, noble_torczynski, superposition>
  trt_seed,           ///< psm<trt, noble_torczynski, noble_torczynski>
  trt_superposition,  ///< psm<trt, noble_torczynski, superposition>: flat in tau
};

[[nodiscard]] constexpr std::string_view to_string(psm_variant v) noexcept {
  switch (v) {
    case psm_variant::bgk_seed:
      return "psm<bgk, noble_torczynski, noble_torczynski>";
    case psm_variant::bgk_superposition:
      return "psm<bgk, noble_torczynski, superposition>";
    case psm_variant::trt_seed:
      return "psm<trt, noble_torczynski, noble_torczynski>";
    case psm_variant::trt_superposition:
      return "psm<trt, noble_torczynski, superposition>";
  }
  return "?";
}

/// Whether the variant relaxes the fluid with TRT (costs more per node than BGK).
[[nodiscard]] constexpr bool uses_trt(psm_variant v) noexcept {
  return v == psm_variant::trt_seed || v == psm_variant::trt_superposition;
}

namespace detail {
struct drag_point {
  double tau;
  double error;  // worst |relative error| over phi = 0.05, 0.1, 0.2
};
struct drag_rows {
  std::span<const drag_point> r3, r8;
};

inline constexpr std::array<drag_point, 4> bgk_seed_r3{
    {{0.75, 0.1035}, {1, 0.2067}, {2, 0.5048}, {5, 0.8424}}};
inline constexpr std::array<drag_point, 4> bgk_seed_r8{
    {{0.75, 0.0117}, {1, 0.0359}, {2, 0.1493}, {5, 0.4681}}};
inline constexpr std::array<drag_point, 3> bgk_sup_r3{{{0.75, 0.0090}, {1, 0.0886}, {1.5, 0.2409}}};
inline constexpr std::array<drag_point, 4> bgk_sup_r8{
    {{0.75, 0.0104}, {1, 0.0085}, {2, 0.1040}, {5, 0.4174}}};
inline constexpr std::array<drag_point, 4> trt_seed_r3{
    {{0.75, 0.1488}, {1, 0.1916}, {2, 0.3287}, {5, 0.5588}}};
inline constexpr std::array<drag_point, 4> trt_seed_r8{
    {{0.75, 0.0239}, {1, 0.0312}, {2, 0.0606}, {5, 0.1428}}};
inline constexpr std::array<drag_point, 4> trt_sup_r3{
    {{0.75, 0.0650}, {1, 0.0686}, {2, 0.0789}, {5, 0.0919}}};
inline constexpr std::array<drag_point, 4> trt_sup_r8{
    {{0.75, 0.0033}, {1, 0.0036}, {2, 0.0069}, {5, 0.0102}}};

[[nodiscard]] constexpr drag_rows drag_table(psm_variant v) noexcept {
  switch (v) {
    case psm_variant::bgk_seed:
      return {bgk_seed_r3, bgk_seed_r8};
    case psm_variant::bgk_superposition:
      return {bgk_sup_r3, bgk_sup_r8};
    case psm_variant::trt_seed:
      return {trt_seed_r3, trt_seed_r8};
    case psm_variant::trt_superposition:
      return {trt_sup_r3, trt_sup_r8};
  }
  return {};
}

[[nodiscard]] inline double interpolate_drag(std::span<const drag_point> row, double tau) noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (row.empty() || tau < row.front().tau - 1e-12 || tau > row.back().tau + 1e-12) return inf;
  for (std::size_t k = 1; k < row.size(); ++k) {
    if (tau <= row[k].tau) {
      const double w = (tau - row[k - 1].tau) / (row[k].tau - row[k - 1].tau);
      return row[k - 1].error + std::clamp(w, 0.0, 1.0) * (row[k].error - row[k - 1].error);
    }
  }
  return row.back().error;
}
}  // namespace detail

/// The tabulated worst drag error of `v` at radius R (lattice units) and tau (header comment).
[[nodiscard]] inline double psm_drag_error(psm_variant v, double radius_lattice, double tau) noexcept {
  const auto rows = detail::drag_table(v);
  if (!(radius_lattice >= 3.0 - 1e-12)) return std::numeric_limits<double>::infinity();
  const double e8 = detail::interpolate_drag(rows.r8, tau);
  if (radius_lattice >= 8.0) return e8;
  return std::max(detail::interpolate_drag(rows.r3, tau), e8);
}

/// The largest tau in [tau_lo, tau_hi] at which `v`'s tabulated drag error at R stays within
/// `bound`; a value below tau_lo when none does.
[[nodiscard]] inline double largest_tau_within(psm_variant v, double radius_lattice, double bound,
                                               double tau_lo, double tau_hi) noexcept {
  if (psm_drag_error(v, radius_lattice, tau_lo) > bound) return tau_lo - 1.0;
  double lo = tau_lo, hi = tau_hi;
  if (psm_drag_error(v, radius_lattice, hi) <= bound) return hi;
  for (int k = 0; k < 60; ++k) {  // bisection: the tabulated error is piecewise linear in tau
    const double mid = 0.5 * (lo + hi);
    (psm_drag_error(v, radius_lattice, mid) <= bound ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace mrfluid
