// Solid fraction of lattice cells covered by particles, for the partially saturated method (PSM).
//
// Conventions (lattice units): the lattice spacing is 1, node i sits at the centre i + 1/2 of its
// cell [i, i + 1), so a position X (in lattice units, measured from the lattice origin) lies in
// cell floor(X). Particles are discs in 2D (the seed's monolayer of spheres, cut by the lattice
// plane through their centres) and spheres in 3D.
//
// - disc_rectangle_area: the exact area of a disc inside an axis-aligned rectangle, in closed form
//   (inclusion-exclusion over four signed "corner" integrals of the circle's chord, each an
//   elementary function). Relative round-off ~1e-15.
// - sphere_box_volume: the volume of a ball inside an axis-aligned box, integrated over x of the
//   exact disc-rectangle area of the cross-section. The integrand is piecewise smooth; it is
//   split at every x where the cross-section circle meets an edge line or a corner of the
//   rectangle, and each piece is integrated by Gauss-Legendre after the substitution
//   x = a + (b - a)(3s^2 - 2s^3), which removes the (x - a)^{1/2} and (x - a)^{3/2} endpoint
//   singularities. Measured worst error per boundary cell (20000 random cells, r in [0.7, 8],
//   against a 64-point rule), in units of the cell volume: 4 points 7e-4, 6 points 1e-5,
//   8 points (the default) 1e-6, 12 points 4e-8, 16 points 4e-9; about 3 us per boundary cell
//   with 8 points (tests/unit/coupling/test_solid_fraction.cpp keeps the 8-point bound).
// - for_each_covered_cell: visits the cells a particle overlaps, found from its bounding box
//   (never by scanning the lattice), wrapping periodic axes and clipping walled ones.
// - solid_coverage: the per-step map node -> particles covering it, with the multi-particle rule
//   (see the class comment).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mrfluid/concepts/collision.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"
#include "mrfluid/core/sizes.hpp"

namespace mrfluid {

namespace detail {

/// Signed area of the disc of radius r centred at the origin inside [0, x] x [0, y] (odd in x and
/// in y). For x, y >= 0 and x^2 + y^2 > r^2 the area is y*xs + S(x) - S(xs), xs = sqrt(r^2 - y^2),
/// with S(t) = integral_0^t sqrt(r^2 - s^2) ds = (t sqrt(r^2 - t^2) + r^2 atan2(t, sqrt(r^2 - t^2)))/2.
/// The atan2 form stays well conditioned where a cell edge is nearly tangent to the circle.
template <class Real>
MRFLUID_ALWAYS_INLINE Real disc_corner_area(Real x, Real y, Real r) noexcept {
  const Real sx = x < Real(0) ? Real(-1) : Real(1);
  const Real sy = y < Real(0) ? Real(-1) : Real(1);
  x = std::min(std::abs(x), r);
  y = std::min(std::abs(y), r);
  Real a;
  if (x * x + y * y <= r * r) {
    a = x * y;
  } else {
    const Real qx = std::sqrt((r - x) * (r + x));  // height of the circle above x
    const Real xs = std::sqrt((r - y) * (r + y));  // where the circle's height equals y
    // S(x) - S(xs) = (x qx - xs y)/2 + r^2 (atan2(x, qx) - atan2(xs, y))/2
    a = y * xs + Real(0.5) * (x * qx - xs * y) + Real(0.5) * r * r * (std::atan2(x, qx) - std::atan2(xs, y));
  }
  return sx * sy * a;
}

/// The part of disc_corner_area that depends on one coordinate: for a column x, t = min(|x|, r),
/// q = sqrt(r^2 - t^2) and angle = atan2(t, q); for a row y, t = min(|y|, r), q = sqrt(r^2 - t^2)
/// and angle = atan2(q, t). area(column, row, r) is disc_corner_area(x, y, r), the same
/// operations in the same order.
template <class Real>
struct corner_line {
  Real t, q, angle, sign;
  // A line at or beyond the circle (t = r > 0, q = +0) has the angles atan2(t, +0) = pi/2 and
  // atan2(+0, t) = +0, constants of the math library: they are taken without the call (the first
  // and last line of every bounding box).
  static corner_line column(Real x, Real r) noexcept {
    static const Real half_pi = std::atan2(Real(1), Real(0));
    const Real t = std::min(std::abs(x), r), q = std::sqrt((r - t) * (r + t));
    const Real angle = q == Real(0) && t > Real(0) ? half_pi : std::atan2(t, q);
    return {t, q, angle, x < Real(0) ? Real(-1) : Real(1)};
  }
  static corner_line row(Real y, Real r) noexcept {
    const Real t = std::min(std::abs(y), r), q = std::sqrt((r - t) * (r + t));
    const Real angle = q == Real(0) && t > Real(0) ? std::atan2(Real(0), Real(1)) : std::atan2(q, t);
    return {t, q, angle, y < Real(0) ? Real(-1) : Real(1)};
  }
  static MRFLUID_ALWAYS_INLINE Real area(const corner_line& c, const corner_line& w, Real r) noexcept {
    Real a;
    if (c.t * c.t + w.t * w.t <= r * r) {
      a = c.t * w.t;
    } else {
      a = w.t * w.q + Real(0.5) * (c.t * c.q - w.q * w.t) + Real(0.5) * r * r * (c.angle - w.angle);
    }
    return c.sign * w.sign * a;
  }
};

/// Gauss-Legendre rule on [0, 1] with N points (nodes by Newton's method on P_N, computed once).
template <class Real, int N>
struct gauss_legendre_01 {
  std::array<Real, N> x{}, w{};
  gauss_legendre_01() noexcept {
    for (int i = 0; i < N; ++i) {
      long double z = std::cos(std::numbers::pi_v<long double> * (i + 0.75L) / (N + 0.5L));
      long double dp = 1;
      for (int it = 0; it < 100; ++it) {
        long double p0 = 1, p1 = z;
        for (int k = 2; k <= N; ++k) {
          const long double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1, p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1);
        const long double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-19L) break;
      }
      x[static_cast<std::size_t>(i)] = static_cast<Real>((1 - z) / 2);
      w[static_cast<std::size_t>(i)] = static_cast<Real>(1 / ((1 - z * z) * dp * dp));
    }
  }
  static const gauss_legendre_01& get() noexcept {
    static const gauss_legendre_01 rule;
    return rule;
  }
};

}  // namespace detail

namespace detail {
/// A cell's extent [x0, x1] along one axis relative to the disc centre c: what the area's tests
/// need from that axis (a caller may compute it once per column or row and share it).
template <class Real>
struct cell_extent {
  Real lo, hi;    ///< x0 - c, x1 - c
  Real near2;     ///< squared distance of the nearest point of [x0, x1] from c
  Real far2;      ///< squared distance of the farthest point
  Real width;     ///< x1 - x0
  bool nonempty;  ///< x1 > x0
  static MRFLUID_ALWAYS_INLINE cell_extent of(Real x0, Real x1, Real c) noexcept {
    const Real a = x0 - c, b = x1 - c;
    const Real n = std::max(std::max(a, Real(0)), -b), f = std::max(-a, b);
    return {a, b, n * n, f * f, x1 - x0, x1 > x0};
  }
};

/// The disc's area in the cell ex x ey (radius r), with the corner areas from corner(k), k = 0..3
/// for the corners (x1, y1), (x0, y1), (x1, y0), (x0, y0) relative to the centre, so that a
/// caller may share the corners of neighbouring cells. Empty and full cells are exact.
template <class Real, class Corner>
MRFLUID_ALWAYS_INLINE Real disc_cell_area(const cell_extent<Real>& ex, const cell_extent<Real>& ey, Real r,
                                          Corner&& corner) noexcept {
  if (!(r > Real(0)) || !ex.nonempty || !ey.nonempty) return Real(0);
  if (ex.near2 + ey.near2 >= r * r) return Real(0);
  if (ex.far2 + ey.far2 <= r * r) return ex.width * ey.width;
  const Real a = corner(0) - corner(1) - corner(2) + corner(3);
  return std::clamp(a, Real(0), ex.width * ey.width);
}
}  // namespace detail

/// Exact area of the disc (centre (cx, cy), radius r) inside [x0, x1] x [y0, y1].
template <class Real>
[[nodiscard]] Real disc_rectangle_area(Real cx, Real cy, Real r, Real x0, Real x1, Real y0,
                                       Real y1) noexcept {
  static_assert(std::is_floating_point_v<Real>, "disc_rectangle_area: Real must be a floating-point type");
  const auto ex = detail::cell_extent<Real>::of(x0, x1, cx), ey = detail::cell_extent<Real>::of(y0, y1, cy);
  return detail::disc_cell_area(ex, ey, r, [&](int k) {
    return detail::disc_corner_area(k == 0 || k == 2 ? ex.hi : ex.lo, k < 2 ? ey.hi : ey.lo, r);
  });
}

/// Volume of the ball (centre c, radius r) inside the box [lo, hi], by Gauss-Legendre quadrature
/// (Points per smooth piece) of the exact cross-section area; see the file comment for its error.
template <int Points = 8, class Real>
[[nodiscard]] Real sphere_box_volume(const Eigen::Matrix<Real, 3, 1>& c, Real r,
                                     const Eigen::Matrix<Real, 3, 1>& lo,
                                     const Eigen::Matrix<Real, 3, 1>& hi) noexcept {
  static_assert(Points >= 1 && Points <= 64, "sphere_box_volume: Points must be in [1, 64]");
  if (!(r > Real(0))) return Real(0);
  Real near2 = 0, far2 = 0;
  for (int k = 0; k < 3; ++k) {
    const Real a = lo[k] - c[k], b = hi[k] - c[k];
    if (!(b > a)) return Real(0);
    const Real n = std::max({a, Real(0), -b}), f = std::max(-a, b);
    near2 += n * n, far2 += f * f;
  }
  const Real box = (hi - lo).prod();
  if (near2 >= r * r) return Real(0);
  if (far2 <= r * r) return box;

  const Real r2 = r * r;
  const Real xa = std::max(lo[0], c[0] - r), xb = std::min(hi[0], c[0] + r);
  // Breakpoints: rho(x)^2 = r^2 - (x - cx)^2 equals the squared distance from (cy, cz) to an edge
  // line or a corner of the cross-section rectangle.
  std::array<Real, 10> d2{};
  const Real ey0 = lo[1] - c[1], ey1 = hi[1] - c[1], ez0 = lo[2] - c[2], ez1 = hi[2] - c[2];
  d2[0] = ey0 * ey0, d2[1] = ey1 * ey1, d2[2] = ez0 * ez0, d2[3] = ez1 * ez1;
  d2[4] = d2[0] + d2[2], d2[5] = d2[0] + d2[3], d2[6] = d2[1] + d2[2], d2[7] = d2[1] + d2[3];
  std::array<Real, 2 + 2 * 8> cuts{};
  std::size_t nc = 0;
  cuts[nc++] = xa;
  cuts[nc++] = xb;
  for (std::size_t k = 0; k < 8; ++k) {
    if (d2[k] < r2) {
      const Real s = std::sqrt(r2 - d2[k]);
      for (const Real x : {c[0] - s, c[0] + s}) {
        if (x > xa && x < xb) cuts[nc++] = x;
      }
    }
  }
  std::sort(cuts.begin(), cuts.begin() + static_cast<std::ptrdiff_t>(nc));
  const auto& gl = detail::gauss_legendre_01<Real, Points>::get();
  Real v = 0;
  for (std::size_t p = 0; p + 1 < nc; ++p) {
    const Real a = cuts[p], len = cuts[p + 1] - a;
    if (!(len > Real(0))) continue;
    Real piece = 0;
    for (std::size_t q = 0; q < static_cast<std::size_t>(Points); ++q) {
      const Real s = gl.x[q];
      const Real x = a + len * s * s * (Real(3) - Real(2) * s);
      const Real dx = len * Real(6) * s * (Real(1) - s);
      const Real u = x - c[0];
      const Real rho = std::sqrt(std::max(r2 - u * u, Real(0)));
      piece += gl.w[q] * dx * disc_rectangle_area(c[1], c[2], rho, lo[1], hi[1], lo[2], hi[2]);
    }
    v += piece;
  }
  return std::clamp(v, Real(0), box);
}

/// Solid fraction of the unit cell with lower corner `cell` covered by the particle (centre x,
/// radius r, lattice units): exact in 2D, quadrature (see sphere_box_volume) in 3D.
template <int Dim, class Real>
[[nodiscard]] Real cell_solid_fraction(const Eigen::Matrix<Real, Dim, 1>& x, Real r,
                                       const Eigen::Matrix<Real, Dim, 1>& cell) noexcept {
  static_assert(Dim == 2 || Dim == 3, "cell_solid_fraction: dimension must be 2 or 3");
  if constexpr (Dim == 2) {
    return disc_rectangle_area(x[0], x[1], r, cell[0], cell[0] + Real(1), cell[1], cell[1] + Real(1));
  } else {
    return sphere_box_volume(x, r, cell, (cell.array() + Real(1)).matrix().eval());
  }
}

/// The lattice the particles are mapped onto: node counts and which axes are periodic.
template <int Dim>
struct lattice_extent {
  static_assert(Dim == 2 || Dim == 3, "lattice_extent: dimension must be 2 or 3");
  std::array<int, Dim> n{};
  std::array<bool, Dim> periodic{};

  [[nodiscard]] std::size_t nodes() const noexcept {
    std::size_t s = 1;
    for (int k = 0; k < Dim; ++k) s *= static_cast<std::size_t>(n[static_cast<std::size_t>(k)]);
    return s;
  }
  /// Linear node index, x fastest: i + nx (j + ny k).
  [[nodiscard]] std::size_t linear(const std::array<int, Dim>& i) const noexcept {
    std::size_t s = 0;
    for (int k = Dim - 1; k >= 0; --k) {
      const auto kk = static_cast<std::size_t>(k);
      s = s * static_cast<std::size_t>(n[kk]) + static_cast<std::size_t>(i[kk]);
    }
    return s;
  }
};

/// Corner lines (columns or rows) of a particle's bounding box up to which for_each_covered_cell
/// (2D) tabulates the corner terms per line (radii up to ~30 lattice units); larger particles take
/// the per-cell path.
inline constexpr int max_corner_lines = 64;

/// Calls f(node, offset, gamma) for every cell the particle (centre x, radius r, lattice units)
/// overlaps with gamma > 0: `node` is the cell's index folded into the lattice (std::array<int,
/// Dim>), `offset` the vector from the particle centre to the node (cell centre) in the image
/// the overlap was found in, so that offset is right across periodic edges. Cells are found from
/// the bounding box [x - r, x + r]; cells beyond a walled axis are skipped. Along a periodic axis
/// the particle must fit in the lattice (2r + 2 <= n) so that no cell is reached from two images.
///
/// With a row range [row0, row1) only the cells of those rows (linear row index y + ny z of the
/// folded cell) are visited, in the same order (solid_coverage's bands).
template <int Dim, class Real, class F>
void for_each_covered_cell(const lattice_extent<Dim>& lat, const Eigen::Matrix<Real, Dim, 1>& x, Real r,
                           F&& f, std::size_t row0 = 0,
                           std::size_t row1 = std::numeric_limits<std::size_t>::max()) {
  using vec = Eigen::Matrix<Real, Dim, 1>;
  std::array<int, Dim> lo{}, hi{};
  for (int k = 0; k < Dim; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    if (lat.periodic[kk]) {
      require(Real(2) * r + Real(2) <= Real(lat.n[kk]), "particle radius", r,
              "a particle must fit in the periodic lattice (2 r + 2 <= n along each periodic axis)");
    }
    // A non-finite or absurd position (a run that blew up) must not reach the integer conversion.
    require(std::isfinite(x[k]) && std::abs(x[k]) < Real(1e9), "particle position (lattice units)", x[k],
            "must be finite and within 1e9 lattice units of the origin");
    lo[kk] = static_cast<int>(std::floor(x[k] - r));
    hi[kk] = static_cast<int>(std::floor(x[k] + r));
    if (!lat.periodic[kk]) lo[kk] = std::max(lo[kk], 0), hi[kk] = std::min(hi[kk], lat.n[kk] - 1);
    if (lo[kk] > hi[kk]) return;
  }
  if constexpr (Dim == 2) {
    // The corner area of detail::disc_corner_area depends on x only through x, sqrt(r^2 - x^2) and
    // atan2 of them, and on y likewise: those are computed once per column and once per row of
    // the particle's bounding box (two atan2 per line instead of two per corner of every boundary
    // cell), then combined per corner by the same expression: the fractions are
    // cell_solid_fraction's bit for bit (tests/unit/coupling).
    const int columns = hi[0] - lo[0] + 2, rows = hi[1] - lo[1] + 2;
    if (columns <= max_corner_lines && rows <= max_corner_lines) {
      std::array<detail::corner_line<Real>, max_corner_lines> col, row;  // NOLINT: set before use
      for (int c = 0; c < columns; ++c)
        col[std::size_t(c)] = detail::corner_line<Real>::column(Real(lo[0] + c) - x[0], r);
      // (row lines only next to a row of cells in [row0, row1): the other rows are skipped below)
      const auto in_rows = [&](int w) {
        if (w < 0 || w + 1 >= rows) return false;
        const int v = (lo[1] + w) % lat.n[1];
        const auto y = std::size_t(v < 0 ? v + lat.n[1] : v);
        return y >= row0 && y < row1;
      };
      for (int w = 0; w < rows; ++w) {
        if (in_rows(w) || in_rows(w - 1))
          row[std::size_t(w)] = detail::corner_line<Real>::row(Real(lo[1] + w) - x[1], r);
      }
      // Per column and row of cells: the folded node coordinate, the tests' extent and the offset
      // of the cell centre (the same values as the per-cell path's).
      std::array<int, max_corner_lines> fold_x, fold_y;                      // NOLINT: set before use
      std::array<detail::cell_extent<Real>, max_corner_lines> ext_x, ext_y;  // NOLINT: set before use
      std::array<Real, max_corner_lines> off_x, off_y;                       // NOLINT: set before use
      const auto fold = [](int v, int n) {
        const int w = v % n;
        return w < 0 ? w + n : w;
      };
      for (int c = 0; c + 1 < columns; ++c) {
        const auto k = std::size_t(c);
        const Real x0 = Real(lo[0] + c);
        fold_x[k] = fold(lo[0] + c, lat.n[0]);
        ext_x[k] = detail::cell_extent<Real>::of(x0, x0 + Real(1), x[0]);
        off_x[k] = x0 + Real(0.5) - x[0];
      }
      for (int w = 0; w + 1 < rows; ++w) {
        const auto k = std::size_t(w);
        const Real y0 = Real(lo[1] + w);
        fold_y[k] = fold(lo[1] + w, lat.n[1]);
        ext_y[k] = detail::cell_extent<Real>::of(y0, y0 + Real(1), x[1]);
        off_y[k] = y0 + Real(0.5) - x[1];
      }
      for (std::size_t w0 = 0; w0 + 1 < std::size_t(rows); ++w0) {
        if (std::size_t(fold_y[w0]) < row0 || std::size_t(fold_y[w0]) >= row1) continue;
        for (std::size_t c0 = 0; c0 + 1 < std::size_t(columns); ++c0) {
          const Real g = detail::disc_cell_area(ext_x[c0], ext_y[w0], r, [&](int k) {
            // corner k: 0 (x1, y1), 1 (x0, y1), 2 (x1, y0), 3 (x0, y0)
            const std::size_t ci = c0 + (k == 0 || k == 2 ? 1 : 0), wi = w0 + (k < 2 ? 1 : 0);
            return detail::corner_line<Real>::area(col[ci], row[wi], r);
          });
          if (!(g > Real(0))) continue;
          const vec offset(off_x[c0], off_y[w0]);
          f(std::array<int, Dim>{fold_x[c0], fold_y[w0]}, static_cast<const vec&>(offset), g);
        }
      }
      return;
    }
  }
  std::array<int, Dim> i = lo;
  while (true) {
    vec corner, offset;
    std::array<int, Dim> node{};
    for (int k = 0; k < Dim; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      corner[k] = Real(i[kk]);
      offset[k] = Real(i[kk]) + Real(0.5) - x[k];
      int w = i[kk] % lat.n[kk];
      node[kk] = w < 0 ? w + lat.n[kk] : w;
    }
    std::size_t row = static_cast<std::size_t>(node[1]);
    if constexpr (Dim == 3) row += static_cast<std::size_t>(lat.n[1]) * static_cast<std::size_t>(node[2]);
    const Real g = row >= row0 && row < row1 ? cell_solid_fraction<Dim, Real>(x, r, corner) : Real(0);
    if (g > Real(0)) f(node, static_cast<const vec&>(offset), g);
    int k = 0;
    for (; k < Dim; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (++i[kk] <= hi[kk]) break;
      i[kk] = lo[kk];
    }
    if (k == Dim) break;
  }
}

/// The map node -> particles covering it, rebuilt each fluid step, with the multi-particle rule:
///
///   gamma_p  = the fraction of the cell covered by particle p (exact area / quadrature volume);
///   if sum_p gamma_p > 1 (particles in contact or overlapping share a cell), every gamma_p is
///   scaled by 1 / sum_p gamma_p, so that the cell's total solid fraction gamma = min(1, sum gamma_p)
///   and each particle keeps its share gamma_p / gamma of the cell's solid collision term (and so
///   of the force it produces; see lbm/psm.hpp).
///
/// Storage: one entry per (node, particle) overlap, holding the node, the particle, gamma_p, the
/// vector from the particle centre to the node and the solid velocity there (v_b = V + omega x r),
/// linked per node through `head` (one int per lattice node, -1 for pure fluid). Rebuilding costs
/// O(covered cells): only the heads of the previous entries are cleared.
///
/// The map is a node field (concepts/collision.hpp): lattice_fluid::step(coverage) hands each
/// covered node's cell(node) to the collision (mrfluid::psm) and splits its rows at runs().
/// Also kept: the covered nodes as sorted runs along x, per row (`runs`), which lattice_fluid's row
/// loop uses so that the uncovered nodes take the vectorised fluid path
/// (concepts/collision.hpp, covered runs). build() finds them from a bit per node (rows padded to
/// 64-bit words, scanned a word at a time for 0/1 transitions: O(nodes / 64 + runs)); no
/// allocation once the capacity of the largest map so far is reached. The runs are split where a
/// node's covering changes between one particle and several: the one-particle runs are uniform
/// (concepts/collision.hpp, run cells), their nodes' fraction and velocity copied field by field
/// in run order (run_cell), and finish() copies the forces psm left there into the entries. So
/// a hand edit of an entry's gamma or velocity does not reach the sweep: rebuild, or call
/// set_velocities().
template <int Dim, class Real = double>
class solid_coverage {
 public:
  static_assert(Dim == 2 || Dim == 3, "solid_coverage: dimension must be 2 or 3");
  using vector = Eigen::Matrix<Real, Dim, 1>;
  using index = std::int32_t;
  static constexpr index none = -1;

  struct entry {
    std::size_t node;  ///< linear node index
    index particle;    ///< particle index
    index next;        ///< next entry of the same node, or none
    Real gamma;        ///< this particle's (capped) solid fraction of the node's cell
    vector offset;     ///< node position minus particle centre (lattice units, nearest image)
    vector velocity;   ///< the particle's velocity at the node, V + omega x offset (lattice units)
    vector force;      ///< out: the force the fluid at this node exerted on the particle (lbm/psm.hpp)
  };

  explicit solid_coverage(const lattice_extent<Dim>& lat) : lat_(lat), head_(checked_nodes(lat), none) {
    nx_ = static_cast<std::size_t>(lat.n[0]);
    words_per_row_ = (nx_ + 63) / 64;
    row_first_.assign(head_.size() / nx_ + 1, 0);
    bits_.assign((row_first_.size() - 1) * words_per_row_, 0);
    shared_.assign(bits_.size(), 0);  // by row as bits_: no word spans two rows, so none two bands
    const std::size_t rows = row_first_.size() - 1;
    rows_per_band_ = std::max<std::size_t>(1, nodes_per_band / nx_);
    bands_.resize((rows + rows_per_band_ - 1) / rows_per_band_);
    for (std::size_t b = 0; b < bands_.size(); ++b)
      bands_[b].row0 = b * rows_per_band_, bands_[b].row1 = std::min(rows, (b + 1) * rows_per_band_);
  }

  [[nodiscard]] const lattice_extent<Dim>& extent() const noexcept { return lat_; }
  /// The node count of `lat`, refused (invalid_parameter naming lattice_extent.n and the bytes
  /// needed) when an extent is not positive, the product overflows or the map would not fit memory.
  static std::size_t checked_nodes(const lattice_extent<Dim>& lat) {
    for (int k = 0; k < Dim; ++k) {
      require(lat.n[static_cast<std::size_t>(k)] > 0, "lattice_extent.n", lat.n[static_cast<std::size_t>(k)],
              "must be positive");
    }
    const std::size_t n = checked_product(lat.n, "lattice_extent.n");
    // head_ (one index per node) and bits_ (one bit per node, rows padded to 64-bit words)
    (void)require_allocation(n, sizeof(index) + 1, "lattice_extent.n", detail::extent_text(lat.n));
    return n;
  }
  [[nodiscard]] std::span<const entry> entries() const noexcept { return {entries_.data(), count_}; }
  [[nodiscard]] std::span<entry> entries() noexcept { return {entries_.data(), count_}; }
  /// One node's view for lbm/psm.hpp, handed to the collision in its context (concepts/collision.hpp,
  /// NodeField): the map's entries and the node's first entry. Valid until the next build().
  struct cell_view {
    using index = solid_coverage::index;
    using real = Real;
    static constexpr int dimension = Dim;
    static constexpr index none = solid_coverage::none;
    entry* entries;  ///< the map's entries, linked per node by entry::next
    index head;      ///< the node's first entry, none for a pure fluid node
  };
  /// The node field's cell (lattice_fluid::step(coverage) calls it at the nodes of the runs).
  [[nodiscard]] cell_view cell(std::size_t node) noexcept { return {entries_.data(), head_[node]}; }

  /// The run cell of a node covered by one particle (concepts/collision.hpp, run cells): that
  /// particle's fraction (in (0, 1]: a single particle's share of a cell is never scaled) and
  /// velocity, copied by build() field by field in run order so that the sweep reads them
  /// contiguously, and the slot its force goes to (finish() copies it into the entry).
  struct run_cell_view {
    using real = Real;
    static constexpr int dimension = Dim;
    const Real* gamma;
    std::array<const Real*, Dim> velocity;
    std::array<Real*, Dim> force;
    std::size_t slot;
  };
  [[nodiscard]] run_cell_view run_cell(std::size_t slot) noexcept {
    run_cell_view c{slot_gamma_.data(), {}, {}, slot};
    for (std::size_t a = 0; a < std::size_t(Dim); ++a) {
      c.velocity[a] = slot_velocity_[a].data();
      c.force[a] = slot_force_[a].data();
    }
    return c;
  }
  /// After a sweep with run cells: their forces into the entries (each band's by the thread that
  /// built it).
  void finish() {
    for_each_band_chunk([&](std::size_t b0, std::size_t b1) {
      const std::size_t end = b1 < bands_.size() ? bands_[b1].first_slot : slots_;
      for (std::size_t k = bands_[b0].first_slot; k < end; ++k) {
        entry& e = entries_[static_cast<std::size_t>(slot_entry_[k])];
        for (std::size_t a = 0; a < std::size_t(Dim); ++a)
          e.force[static_cast<Eigen::Index>(a)] = slot_force_[a][k];
      }
    });
  }

  /// Rows per band: the map's unit of work for threads (nodes_per_band whole rows). A sweep whose
  /// threads take the rows of the same band chunks (lattice_fluid does) reads what its own thread
  /// built.
  [[nodiscard]] std::size_t rows_per_band() const noexcept { return rows_per_band_; }

  /// For each particle p, out[p] = the sum over its entries of term(entry), in a fixed order that
  /// does not depend on the thread count: each band sums its particles' entries (in entry order,
  /// on the band's thread) into `partial` (one T per (particle, band) pair), then each particle's
  /// partials are added to out[p] in band order. out must hold particle_count() values.
  template <class T, class Term>
  void reduce_per_particle(std::span<T> out, std::vector<T>& partial, Term&& term) const {
    partial.resize(band_range_.size());
    for_each_band_chunk([&](std::size_t b0, std::size_t b1) {
      for (std::size_t k = band_pair_first_[b0]; k < band_pair_first_[b1]; ++k) {
        T sum{};
        for (std::size_t e = band_range_[k][0]; e < band_range_[k][1]; ++e) sum += term(entries_[e]);
        partial[k] = sum;
      }
    });
    const std::size_t n = particle_count();
    require(out.size() >= n, "out", out.size(), "one value per particle of the map is needed");
    parallel_for(
        n,
        [&](std::size_t first, std::size_t last) {
          for (std::size_t p = first; p < last; ++p)
            for (std::size_t j = pair_begin_[p]; j < pair_begin_[p + 1]; ++j)
              out[p] += partial[pair_slot_[j]];
        },
        256);
  }

  /// First entry of a node (none for a pure fluid node); follow entry::next.
  [[nodiscard]] index head(std::size_t node) const noexcept { return head_[node]; }
  [[nodiscard]] const std::vector<index>& heads() const noexcept { return head_; }

  /// Every covered node as runs [lo, hi) of linear node indices along x, sorted, disjoint, none
  /// crossing a row (a run ends at x = nx - 1; one at x = 0 starts the row).
  [[nodiscard]] std::span<const node_run> runs() const noexcept { return runs_; }
  /// The runs of the rows that hold nodes first .. first + count - 1 (a superset of the runs
  /// meeting that window; empty for count == 0).
  [[nodiscard]] std::span<const node_run> runs(std::size_t first, std::size_t count) const noexcept {
    if (count == 0 || runs_.empty()) return {};
    const std::size_t r0 = first / nx_, r1 = (first + count - 1) / nx_ + 1;
    const std::size_t rows = row_first_.size() - 1;
    const std::size_t b = row_first_[std::min(r0, rows)], e = row_first_[std::min(r1, rows)];
    return std::span<const node_run>(runs_.data() + b, e - b);
  }

  /// Total solid fraction of a node's cell, min(1, sum of gamma_p).
  [[nodiscard]] Real gamma(std::size_t node) const noexcept {
    Real g = 0;
    for (index e = head_[node]; e != none; e = entries_[static_cast<std::size_t>(e)].next) {
      g += entries_[static_cast<std::size_t>(e)].gamma;
    }
    return std::min(g, Real(1));
  }

  /// Empties the map (every node pure fluid).
  void clear() {
    // each band by the thread that built it (its heads and bits stay in that core's cache)
    for_each_band_chunk([&](std::size_t first, std::size_t last) {
      for (std::size_t b = first; b < last; ++b) clear_band(bands_[b]);
    });
    count_ = 0;
    runs_.clear();
    std::fill(row_first_.begin(), row_first_.end(), std::size_t(0));
    slots_ = 0;
    pair_begin_.assign(1, 0);
  }

  /// Rebuilds the map from particle centres x, radii r, velocities v and angular velocities w, all
  /// in lattice units (w: a scalar, the z-component, in 2D; a 3-vector in 3D).
  template <class Angular>
  void build(const std::vector<vector>& x, const std::vector<Real>& r, const std::vector<vector>& v,
             const std::vector<Angular>& w) {
    require(r.size() == x.size() && v.size() == x.size() && w.size() == x.size(), "particle arrays", x.size(),
            "positions, radii, velocities and angular velocities must have the same length");
    require(x.size() < std::size_t(INT32_MAX), "particles", x.size(), "at most 2^31 - 1");
    clear();
    bin_particles(x, r);  // checks every particle first: the band sweeps below do not throw
    // Each band maps its particles into its own rows, in particle order, with its own entries,
    // links, bits, shared nodes and runs (so a thread reads back what it wrote); the bands are then
    // placed one after the other.
    const std::size_t chunks = chunk_count(bands_.size());
    parallel_chunks(bands_.size(), chunks, [&](std::size_t c, std::size_t first, std::size_t last) {
      for (std::size_t b = first; b < last; ++b) map_band(b, c == 0, x, r, v, w);
    });
    std::size_t runs = 0;
    for (band_state& b : bands_) {
      if (!b.direct) b.first = count_, count_ += b.count;
      b.first_run = runs, b.first_slot = slots_;
      runs += b.runs.size(), slots_ += b.slots;
    }
    require(count_ < std::size_t(INT32_MAX), "coverage entries", count_,
            "at most 2^31 - 1 (node, particle) overlaps");
    if (entries_.size() < count_) entries_.resize(count_);  // the storage grows only
    runs_.resize(runs);
    if (slot_entry_.size() < slots_) {
      slot_entry_.resize(slots_);
      slot_gamma_.resize(slots_);
      for (std::size_t a = 0; a < std::size_t(Dim); ++a)
        slot_velocity_[a].resize(slots_), slot_force_[a].resize(slots_);
    }
    for_each_band_chunk([&](std::size_t first, std::size_t last) {
      for (std::size_t b = first; b < last; ++b) place_band(b);
    });
    row_first_.back() = runs_.size();
  }

  /// Refreshes the solid velocity of every entry, V + omega x offset, keeping the fractions (for a
  /// particle whose velocity changed but whose position did not, e.g. a fixed axis of rotation).
  template <class Angular>
  void set_velocities(const std::vector<vector>& v, const std::vector<Angular>& w) {
    for (entry& e : entries()) {
      const auto p = static_cast<std::size_t>(e.particle);
      require(p < v.size() && p < w.size(), "particle velocities", v.size(), "one per particle of the map");
      e.velocity = v[p] + cross(w[p], e.offset);
    }
    for (std::size_t k = 0; k < slots_; ++k) {
      const entry& e = entries_[static_cast<std::size_t>(slot_entry_[k])];
      for (std::size_t a = 0; a < std::size_t(Dim); ++a)
        slot_velocity_[a][k] = e.velocity[static_cast<Eigen::Index>(a)];
    }
  }

  /// Convenience: builds from a particle_set-like object whose quantities are in lattice units.
  template <class Particles>
  void build(const Particles& ps) {
    build(ps.position, ps.radius, ps.velocity, ps.omega);
  }

  /// The number of particles of the last build.
  [[nodiscard]] std::size_t particle_count() const noexcept { return pair_begin_.size() - 1; }

  /// omega x r: in 2D omega is the z-component, so omega x (rx, ry) = omega (-ry, rx).
  template <class Angular>
  static vector cross(const Angular& w, const vector& off) noexcept {
    if constexpr (Dim == 2) {
      return vector(-w * off[1], w * off[0]);
    } else {
      return w.cross(off);
    }
  }

  /// Nodes per band (rounded to whole rows): the map's unit of work for threads. Fixed by the
  /// lattice alone, so the map (and every sum over it) does not depend on the thread count.
  static constexpr std::size_t nodes_per_band = 16384;

 private:
  /// Calls f(b0, b1) for the bands of each thread (contiguous chunks, in parallel): the partition
  /// every pass over the bands uses, so a band's data stay with one thread.
  template <class F>
  void for_each_band_chunk(F&& f) const {
    parallel_chunks(bands_.size(), chunk_count(bands_.size()),
                    [&](std::size_t, std::size_t b0, std::size_t b1) { f(b0, b1); });
  }

  /// One band of rows [row0, row1): what build() made there before placing it.
  struct band_state {
    std::size_t row0 = 0, row1 = 0;
    std::vector<entry> entries;             ///< this band's entries unless direct (band-local indices)
    std::size_t count = 0;                  ///< its entries
    bool direct = false;                    ///< written straight into entries_ (global indices)
    std::vector<node_run> runs;             ///< its runs (slots counted from the band's first)
    std::vector<std::size_t> shared_nodes;  ///< its nodes covered by several particles
    std::size_t slots = 0;                  ///< its run cells
    std::size_t first = 0, first_run = 0, first_slot = 0;  ///< where it was placed
  };

  /// Resets the band's nodes to pure fluid (its heads, bits and shared bits, through its runs).
  void clear_band(band_state& b) noexcept {
    for (const node_run& r : b.runs) {
      std::fill(head_.begin() + std::ptrdiff_t(r.lo), head_.begin() + std::ptrdiff_t(r.hi), none);
      const std::size_t row = r.lo / nx_, x0 = r.lo - row * nx_, x1 = r.hi - row * nx_;
      std::uint64_t* word = bits_.data() + row * words_per_row_;
      for (std::size_t k = x0 / 64; k <= (x1 - 1) / 64; ++k) word[k] = 0;
    }
    for (const std::size_t n : b.shared_nodes) shared_[shared_bit(n) / 64] = 0;
    b.runs.clear(), b.shared_nodes.clear();
    b.slots = 0, b.count = 0;
  }

  /// The bands each particle reaches (checked: positive radius, finite position, fits a periodic
  /// axis), as pairs (particle, band) in particle order, and each band's pairs in particle order.
  void bin_particles(const std::vector<vector>& x, const std::vector<Real>& r) {
    // the bands of each particle on threads (chunks of particles, each into its own list, joined
    // in chunk order = particle order); a bad radius stops at the first, as a serial loop would
    const std::size_t chunks = chunk_count(x.size(), particles_per_chunk);
    chunk_bands_.prepare(chunks);
    band_count_.resize(x.size());
    parallel_chunks(x.size(), chunks, [&](std::size_t c, std::size_t first, std::size_t last) {
      std::vector<std::uint32_t>& out = chunk_bands_.start(c);
      std::array<std::size_t, 2 * max_corner_lines> bands{};
      for (std::size_t p = first; p < last; ++p) {
        if (!(r[p] > Real(0))) require(false, "radius[" + std::to_string(p) + "]", r[p], "must be positive");
        std::size_t count = 0;
        bool sorted = true;
        for_each_covered_row_range(p, x[p], r[p], [&](std::size_t row0, std::size_t row1) {
          for (std::size_t b = row0 / rows_per_band_, e = row1 / rows_per_band_; b <= e; ++b) {
            if (count > 0 && bands[count - 1] >= b) {  // a band seen already (3D slices, wraps)
              if (std::find(bands.begin(), bands.begin() + std::ptrdiff_t(count), b) !=
                  bands.begin() + std::ptrdiff_t(count))
                continue;
              sorted = false;
            }
            if (count < bands.size()) bands[count++] = b;
          }
        });
        if (!sorted) std::sort(bands.begin(), bands.begin() + std::ptrdiff_t(count));
        for (std::size_t k = 0; k < count; ++k) out.push_back(static_cast<std::uint32_t>(bands[k]));
        band_count_[p] = count;
      }
    });
    pair_band_.clear();
    chunk_bands_.append_to(pair_band_);
    pair_begin_.resize(x.size() + 1);
    pair_begin_[0] = 0;
    for (std::size_t p = 0; p < x.size(); ++p) pair_begin_[p + 1] = pair_begin_[p] + band_count_[p];
    band_range_.resize(pair_band_.size());
    pair_slot_.resize(pair_band_.size());
    // counting sort of the pairs by band (stable: particle order within a band)
    band_pair_first_.assign(bands_.size() + 1, 0);
    for (const std::uint32_t b : pair_band_) ++band_pair_first_[b + 1];
    for (std::size_t b = 0; b < bands_.size(); ++b) band_pair_first_[b + 1] += band_pair_first_[b];
    band_pairs_.resize(pair_band_.size());
    band_fill_.assign(band_pair_first_.begin(), band_pair_first_.end() - 1);
    for (std::size_t p = 0; p + 1 < pair_begin_.size(); ++p) {
      for (std::size_t k = pair_begin_[p]; k < pair_begin_[p + 1]; ++k) {
        pair_slot_[k] = band_fill_[pair_band_[k]];
        band_pairs_[band_fill_[pair_band_[k]]++] = static_cast<std::uint32_t>(p);
      }
    }
  }

  /// Calls f(row0, row1) for the rows row0 .. row1 (linear index y + ny z, folded; contiguous) of
  /// the particle's bounding box: one range per z slice, two where y wraps around.
  template <class F>
  void for_each_covered_row_range(std::size_t p, const vector& x, Real r, F&& f) const {
    std::array<int, Dim> lo{}, hi{};
    for (int k = 0; k < Dim; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      if (lat_.periodic[kk]) {
        require(Real(2) * r + Real(2) <= Real(lat_.n[kk]), "particle radius", r,
                "a particle must fit in the periodic lattice (2 r + 2 <= n along each periodic axis)");
      }
      if (!(std::isfinite(x[k]) && std::abs(x[k]) < Real(1e9)))
        require(
            false, "particle position (lattice units)", x[k],
            "must be finite and within 1e9 lattice units of the origin (particle " + std::to_string(p) + ")");
      lo[kk] = static_cast<int>(std::floor(x[k] - r));
      hi[kk] = static_cast<int>(std::floor(x[k] + r));
      if (!lat_.periodic[kk]) lo[kk] = std::max(lo[kk], 0), hi[kk] = std::min(hi[kk], lat_.n[kk] - 1);
      if (lo[kk] > hi[kk]) return;
    }
    const auto fold = [](int v, int n) {
      const int m = v % n;
      return static_cast<std::size_t>(m < 0 ? m + n : m);
    };
    const auto ny = static_cast<std::size_t>(lat_.n[1]);
    // the y rows of one z slice at row offset `base`: folded, split where they wrap
    const auto slice = [&](std::size_t base) {
      const std::size_t y0 = fold(lo[1], lat_.n[1]), y1 = fold(hi[1], lat_.n[1]);
      if (y0 <= y1) {
        f(base + y0, base + y1);
      } else {
        f(base + y0, base + ny - 1);
        f(base, base + y1);
      }
    };
    if constexpr (Dim == 2) {
      slice(0);
    } else {
      for (int z = lo[2]; z <= hi[2]; ++z) slice(ny * fold(z, lat_.n[2]));
    }
  }

  /// Direct: the band's entries go straight into entries_ behind count_ (global indices; the
  /// bands of the first thread), otherwise into the band's own list (band-local indices, placed
  /// later).
  // flatten: the cell visitor and its callback inlined into one loop (as the serial map was).
  template <class Angular>
  [[gnu::flatten]] void map_band(std::size_t bi, bool direct, const std::vector<vector>& x,
                                 const std::vector<Real>& r, const std::vector<vector>& v,
                                 const std::vector<Angular>& w) {
    band_state& b = bands_[bi];
    b.direct = direct;
    std::vector<entry>& out = direct ? entries_ : b.entries;
    const std::size_t start = direct ? count_ : 0;
    std::size_t n = start;
    const std::size_t node0 = b.row0 * nx_, node1 = b.row1 * nx_;
    for (std::size_t k = band_pair_first_[bi]; k < band_pair_first_[bi + 1]; ++k) {
      const std::size_t p = band_pairs_[k];
      const std::size_t begin = n;
      for_each_covered_cell<Dim, Real>(
          lat_, x[p], r[p],
          [&](const std::array<int, Dim>& cell, const vector& off, Real g) {
            const std::size_t node = lat_.linear(cell);
            if (node < node0 || node >= node1) return;
            const index previous = head_[node];
            const entry e{node, static_cast<index>(p),   previous,      g,
                          off,  v[p] + cross(w[p], off), vector::Zero()};
            if (n == out.size()) {
              out.push_back(e);
            } else {
              out[n] = e;
            }
            const std::size_t bit = bit_index(cell);
            bits_[bit / 64] |= std::uint64_t(1) << (bit % 64);
            if (previous != none) {  // a node covered by several particles, listed once
              std::uint64_t& word = shared_[shared_bit(node) / 64];
              const std::uint64_t mask = std::uint64_t(1) << (shared_bit(node) % 64);
              if ((word & mask) == 0) word |= mask, b.shared_nodes.push_back(node);
            }
            head_[node] = static_cast<index>(n++);
          },
          b.row0, b.row1);
      band_range_[k] = {begin, n};
    }
    b.count = n - start;
    if (direct) b.first = start, count_ = n;
    // The multi-particle rule: scale a cell's fractions down to a total of one.
    for (const std::size_t node : b.shared_nodes) {
      Real sum = 0;
      for (index k = head_[node]; k != none; k = out[static_cast<std::size_t>(k)].next)
        sum += out[static_cast<std::size_t>(k)].gamma;
      if (sum > Real(1)) {
        for (index k = head_[node]; k != none; k = out[static_cast<std::size_t>(k)].next)
          out[static_cast<std::size_t>(k)].gamma /= sum;
      }
    }
    for (std::size_t row = b.row0; row < b.row1; ++row) {
      row_first_[row] = b.runs.size();  // band-local until placed
      scan_row(row, b);
    }
  }

  /// Band b placed at its offsets: entries copied with global links, heads made global, runs and
  /// run cells written, the particles' entry ranges made global.
  void place_band(std::size_t bi) {
    band_state& b = bands_[bi];
    if (!b.direct) {
      const auto first = static_cast<index>(b.first);
      for (std::size_t k = 0; k < b.count; ++k) {
        entry e = b.entries[k];
        if (e.next != none) e.next += first;
        // the node's head is its last (highest) local entry: made global once, at that entry
        if (head_[e.node] == static_cast<index>(k)) head_[e.node] = static_cast<index>(k) + first;
        entries_[b.first + k] = e;
      }
      for (std::size_t k = band_pair_first_[bi]; k < band_pair_first_[bi + 1]; ++k)
        band_range_[k][0] += b.first, band_range_[k][1] += b.first;
    }
    for (std::size_t row = b.row0; row < b.row1; ++row) row_first_[row] += b.first_run;
    std::size_t slot = b.first_slot;
    for (std::size_t k = 0; k < b.runs.size(); ++k) {
      node_run run = b.runs[k];
      if (run.uniform) {
        run.slot = slot;
        for (std::size_t n = run.lo; n < run.hi; ++n, ++slot) {
          const auto e = static_cast<std::size_t>(head_[n]);
          slot_entry_[slot] = static_cast<index>(e);
          slot_gamma_[slot] = entries_[e].gamma;
          for (std::size_t a = 0; a < std::size_t(Dim); ++a)
            slot_velocity_[a][slot] = entries_[e].velocity[static_cast<Eigen::Index>(a)];
        }
      }
      runs_[b.first_run + k] = run;
    }
  }

  /// The bit of a covered cell in bits_ (its row from the cell's coordinates: no division).
  [[nodiscard]] std::size_t bit_index(const std::array<int, Dim>& cell) const noexcept {
    std::size_t row = static_cast<std::size_t>(cell[1]);
    if constexpr (Dim == 3) row += static_cast<std::size_t>(lat_.n[1]) * static_cast<std::size_t>(cell[2]);
    return row * words_per_row_ * 64 + static_cast<std::size_t>(cell[0]);
  }

  // A node's bit in shared_: laid out by row as bits_, so that the bands (whole rows), mapped on
  // different threads, never write the same word.
  [[nodiscard]] std::size_t shared_bit(std::size_t node) const noexcept {
    const std::size_t row = node / nx_;
    return row * words_per_row_ * 64 + (node - row * nx_);
  }

  /// The runs of row r (0/1 transitions of each word of its bits) appended to the band's.
  void scan_row(std::size_t r, band_state& b) const {
    const std::size_t off = r * nx_;
    const std::uint64_t* word = bits_.data() + r * words_per_row_;
    bool in = false;
    std::size_t lo = 0;
    for (std::size_t k = 0; k < words_per_row_; ++k) {
      const std::uint64_t m = word[k];
      // bit j of t: node 64 k + j differs from the node before it (a run starts or ends there)
      std::uint64_t t = m ^ ((m << 1) | std::uint64_t(in ? 1 : 0));
      while (t != 0) {
        const std::size_t x = 64 * k + static_cast<std::size_t>(std::countr_zero(t));
        if (!in) {
          lo = x;
        } else {
          add_run(off, off + lo, off + x, b);
        }
        in = !in;
        t &= t - 1;
      }
    }
    if (in) add_run(off, off + lo, off + nx_, b);  // a run that ends the row
  }

  /// Whether a covered node gets a run cell: one covering particle, not at either end of its row.
  /// row_bit: the row's first bit in shared_ (shared_bit of its first node).
  [[nodiscard]] bool one_particle(std::size_t node, std::size_t row_offset,
                                  std::size_t row_bit) const noexcept {
    const std::size_t x = node - row_offset, bit = row_bit + x;
    return x != 0 && x + 1 != nx_ && ((shared_[bit / 64] >> (bit % 64)) & 1U) == 0;
  }

  /// The covered run [lo, hi) of the row at row_offset, split into uniform runs (one particle per
  /// node; their run cells are counted here and filled by place_band) and the others.
  void add_run(std::size_t row_offset, std::size_t lo, std::size_t hi, band_state& b) const {
    const std::size_t row_bit = shared_bit(row_offset);
    for (std::size_t s = lo; s < hi;) {
      const bool one = one_particle(s, row_offset, row_bit);
      std::size_t e = s + 1;
      while (e < hi && one_particle(e, row_offset, row_bit) == one) ++e;
      node_run run{s, e};
      if (one) {
        run.uniform = true;
        run.slot = b.slots;
        b.slots += e - s;
      }
      b.runs.push_back(run);
      s = e;
    }
  }

  lattice_extent<Dim> lat_;
  std::size_t nx_ = 1, rows_per_band_ = 1;
  std::vector<index> head_;
  std::vector<entry> entries_;  ///< the first count_ are the map's (the storage grows only)
  std::size_t count_ = 0;
  std::size_t words_per_row_ = 1;
  std::vector<std::uint64_t> bits_;     ///< bit x % 64 of word x / 64 of a row: a particle covers node x
  std::vector<std::uint64_t> shared_;   ///< by row as bits_ (shared_bit): several particles cover the node
  std::vector<node_run> runs_;          ///< covered nodes as runs along x, sorted
  std::vector<std::size_t> row_first_;  ///< per row: its first run in runs_ (rows + 1 entries)
  std::vector<band_state> bands_;
  // The (particle, band) pairs of the last build, in particle order (pair_begin_ per particle:
  // pair_band_ the band, pair_slot_ its place in band order) and in band order (band_pair_first_
  // per band: band_pairs_ the particle, band_range_ its entries there; written by the band's thread).
  std::vector<std::uint32_t> pair_band_;
  std::vector<std::size_t> pair_begin_{0}, pair_slot_;
  chunk_lists<std::uint32_t> chunk_bands_;  ///< bin_particles on threads
  std::vector<std::size_t> band_count_;     ///< bands per particle
  std::vector<std::size_t> band_pair_first_, band_fill_;
  std::vector<std::uint32_t> band_pairs_;
  std::vector<std::array<std::size_t, 2>> band_range_;
  // Run cells (nodes covered by one particle), in the order of the uniform runs: the entry, its
  // fraction and velocity, and the force the sweep leaves for finish().
  std::size_t slots_ = 0;  ///< run cells in use
  std::vector<index> slot_entry_;
  std::vector<Real> slot_gamma_;
  std::array<std::vector<Real>, Dim> slot_velocity_, slot_force_;
};

}  // namespace mrfluid
