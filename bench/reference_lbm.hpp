// Hand-written, fully fused reference kernels: D2Q9 BGK on a periodic grid, no policy machinery.
//
// They are the yardstick for the library's solver: the same scheme written as one plain loop, so
// the benchmark shows what the library's abstractions cost. Two streaming schemes:
//
//   pull (two lattices): f_i(x, t+1) = C[ f(x - c_., t) ]_i, read from src, written to dst;
//   AA pattern (one lattice, in place, Bailey et al. 2009): an even step collides each node in
//     place and stores population i in slot opposite(i); an odd step reads population i from
//     slot opposite(i) of node x - c_i, collides, and writes it to slot i of node x + c_i. Every
//     node reads and writes exactly the same memory locations, so no second lattice is needed.
//     After an odd step the lattice is in natural order again.
//
// BGK (seed Eqs. 3.3, 3.5, 3.7): rho = sum f_i, u = sum f_i c_i / rho,
//   f_i^eq = w_i rho (1 + 3 c_i.u + 9/2 (c_i.u)^2 - 3/2 u.u),  f_i <- f_i - omega (f_i - f_i^eq),
// omega = 1/tau. Directions as mrfluid::D2Q9 (seed Eq. 3.2): 0 rest; 1 E, 2 N, 3 W, 4 S;
// 5 NE, 6 NW, 7 SW, 8 SE.
//
// Layout: structure of arrays, population i of node (x, y) at f[i * stride + x + nx * y], with
// stride >= nx * ny (padding the stride by a few cache lines keeps the nine streams of a
// power-of-two grid out of the same cache sets). nx, ny >= 3.
//
// Vectorisation: the x loops carry `#pragma GCC ivdep`. GCC does not use __restrict__ on local
// pointers derived from one buffer, and the nine-array loops exceed its limit of run-time alias
// checks, so without the pragma the loops stay scalar (about 2x slower in cache, float 4x).
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace mrfluid::bench::reference {

/// The direction order of mrfluid::D2Q9.
inline constexpr int d2q9_cx[9] = {0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr int d2q9_cy[9] = {0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr int d2q9_opposite[9] = {0, 3, 4, 1, 2, 7, 8, 5, 6};

/// A std::allocator that aligns to cache lines (64 bytes).
template <class T>
struct cache_aligned_allocator {
  using value_type = T;
  cache_aligned_allocator() = default;
  template <class U>
  cache_aligned_allocator(const cache_aligned_allocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64))); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(64)); }
  template <class U>
  bool operator==(const cache_aligned_allocator<U>&) const noexcept {
    return true;
  }
};

/// Structure-of-arrays D2Q9 populations with a padded stride, 64-byte aligned.
template <class Real>
struct d2q9_populations {
  std::size_t nx, ny, stride;
  std::vector<Real, cache_aligned_allocator<Real>> f;

  /// stride = nx ny + pad_values.
  d2q9_populations(std::size_t nx_, std::size_t ny_, std::size_t pad_values)
      : nx(nx_), ny(ny_), stride(nx_ * ny_ + pad_values), f(9 * stride, Real(0)) {}

  /// The stride mrfluid::population_storage uses: nodes rounded up to whole cache lines, plus
  /// pad_lines cache lines.
  static d2q9_populations padded_like_library(std::size_t nx_, std::size_t ny_, std::size_t pad_lines = 3) {
    constexpr std::size_t per_line = 64 / sizeof(Real);
    const std::size_t nodes = nx_ * ny_;
    return d2q9_populations(nx_, ny_,
                            (nodes + per_line - 1) / per_line * per_line - nodes + pad_lines * per_line);
  }

  Real& operator()(int i, std::size_t x, std::size_t y) {
    return f[static_cast<std::size_t>(i) * stride + x + nx * y];
  }
  const Real& operator()(int i, std::size_t x, std::size_t y) const {
    return f[static_cast<std::size_t>(i) * stride + x + nx * y];
  }

  /// Equilibrium at density rho and velocity (ux, uy) everywhere given by a callable.
  template <class F>
  void set_equilibrium(F&& rho_u) {
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x) {
        const auto [rho, ux, uy] = rho_u(x, y);
        for (int i = 0; i < 9; ++i) (*this)(i, x, y) = equilibrium(i, Real(rho), Real(ux), Real(uy));
      }
  }

  static Real equilibrium(int i, Real rho, Real ux, Real uy) {
    const Real w = i == 0 ? Real(4) / Real(9) : (i < 5 ? Real(1) / Real(9) : Real(1) / Real(36));
    const Real cu = Real(d2q9_cx[i]) * ux + Real(d2q9_cy[i]) * uy;
    return w * rho * (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - Real(1.5) * (ux * ux + uy * uy));
  }
};

/// The BGK collision of one node, written out for D2Q9 (f0..f8 in, out).
template <class Real>
__attribute__((always_inline)) inline void d2q9_bgk(Real& f0, Real& f1, Real& f2, Real& f3, Real& f4,
                                                    Real& f5, Real& f6, Real& f7, Real& f8, Real omega) {
  const Real rho = ((f0 + f1) + (f2 + f3)) + ((f4 + f5) + (f6 + f7)) + f8;
  const Real inv_rho = Real(1) / rho;
  const Real ux = ((f1 - f3) + (f5 - f6) + (f8 - f7)) * inv_rho;
  const Real uy = ((f2 - f4) + (f5 + f6) - (f7 + f8)) * inv_rho;
  const Real usq = Real(1.5) * (ux * ux + uy * uy);
  const Real w0r = Real(4) / Real(9) * rho, w1r = Real(1) / Real(9) * rho, w2r = Real(1) / Real(36) * rho;
  const Real one = Real(1) - usq;
  const Real ax = Real(3) * ux, ay = Real(3) * uy;
  const Real ax2 = Real(0.5) * ax * ax, ay2 = Real(0.5) * ay * ay;
  const Real d5 = ax + ay, d6 = ay - ax;  // NE (and SW = -NE), NW (and SE = -NW)
  const Real d52 = Real(0.5) * d5 * d5, d62 = Real(0.5) * d6 * d6;
  f0 += omega * (w0r * one - f0);
  f1 += omega * (w1r * (one + ax + ax2) - f1);
  f3 += omega * (w1r * (one - ax + ax2) - f3);
  f2 += omega * (w1r * (one + ay + ay2) - f2);
  f4 += omega * (w1r * (one - ay + ay2) - f4);
  f5 += omega * (w2r * (one + d5 + d52) - f5);
  f7 += omega * (w2r * (one - d5 + d52) - f7);
  f6 += omega * (w2r * (one + d6 + d62) - f6);
  f8 += omega * (w2r * (one - d6 + d62) - f8);
}

/// One fused stream (pull) + collide step from src to dst.
template <class Real>
void d2q9_bgk_pull(const d2q9_populations<Real>& src, d2q9_populations<Real>& dst, Real omega) {
  const std::size_t nx = src.nx, ny = src.ny, s = src.stride;
  const Real* const sf = src.f.data();
  Real* const df = dst.f.data();
  for (std::size_t y = 0; y < ny; ++y) {
    const std::size_t ym = (y == 0 ? ny - 1 : y - 1) * nx, y0 = y * nx, yp = (y + 1 == ny ? 0 : y + 1) * nx;
    // Rows each population is pulled from: i comes from x - c_i.
    const Real* __restrict__ s0 = sf + 0 * s + y0;
    const Real* __restrict__ s1 = sf + 1 * s + y0;
    const Real* __restrict__ s2 = sf + 2 * s + ym;
    const Real* __restrict__ s3 = sf + 3 * s + y0;
    const Real* __restrict__ s4 = sf + 4 * s + yp;
    const Real* __restrict__ s5 = sf + 5 * s + ym;
    const Real* __restrict__ s6 = sf + 6 * s + ym;
    const Real* __restrict__ s7 = sf + 7 * s + yp;
    const Real* __restrict__ s8 = sf + 8 * s + yp;
    Real* __restrict__ d0 = df + 0 * s + y0;
    Real* __restrict__ d1 = df + 1 * s + y0;
    Real* __restrict__ d2 = df + 2 * s + y0;
    Real* __restrict__ d3 = df + 3 * s + y0;
    Real* __restrict__ d4 = df + 4 * s + y0;
    Real* __restrict__ d5 = df + 5 * s + y0;
    Real* __restrict__ d6 = df + 6 * s + y0;
    Real* __restrict__ d7 = df + 7 * s + y0;
    Real* __restrict__ d8 = df + 8 * s + y0;
    const auto node = [=](std::size_t x, std::size_t xm, std::size_t xp) __attribute__((always_inline)) {
      Real f0 = s0[x], f1 = s1[xm], f2 = s2[x], f3 = s3[xp], f4 = s4[x];
      Real f5 = s5[xm], f6 = s6[xp], f7 = s7[xp], f8 = s8[xm];
      d2q9_bgk(f0, f1, f2, f3, f4, f5, f6, f7, f8, omega);
      d0[x] = f0, d1[x] = f1, d2[x] = f2, d3[x] = f3, d4[x] = f4;
      d5[x] = f5, d6[x] = f6, d7[x] = f7, d8[x] = f8;
    };
    node(0, nx - 1, 1);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the nine rows are distinct arrays: no dependence between nodes
#endif
    for (std::size_t x = 1; x + 1 < nx; ++x) node(x, x - 1, x + 1);
    node(nx - 1, nx - 2, 0);
  }
}

/// AA pattern, even step: collide in place, population i stored in slot opposite(i).
template <class Real>
void d2q9_bgk_aa_even(d2q9_populations<Real>& lattice, Real omega) {
  const std::size_t n = lattice.nx * lattice.ny, s = lattice.stride;
  Real* __restrict__ p0 = lattice.f.data();
  Real* __restrict__ p1 = p0 + s;
  Real* __restrict__ p2 = p0 + 2 * s;
  Real* __restrict__ p3 = p0 + 3 * s;
  Real* __restrict__ p4 = p0 + 4 * s;
  Real* __restrict__ p5 = p0 + 5 * s;
  Real* __restrict__ p6 = p0 + 6 * s;
  Real* __restrict__ p7 = p0 + 7 * s;
  Real* __restrict__ p8 = p0 + 8 * s;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the nine rows are distinct arrays: no dependence between nodes
#endif
  for (std::size_t k = 0; k < n; ++k) {
    Real f0 = p0[k], f1 = p1[k], f2 = p2[k], f3 = p3[k], f4 = p4[k], f5 = p5[k], f6 = p6[k], f7 = p7[k],
         f8 = p8[k];
    d2q9_bgk(f0, f1, f2, f3, f4, f5, f6, f7, f8, omega);
    p0[k] = f0, p3[k] = f1, p4[k] = f2, p1[k] = f3, p2[k] = f4;
    p7[k] = f5, p8[k] = f6, p5[k] = f7, p6[k] = f8;
  }
}

/// AA pattern, odd step: population i read from slot opposite(i) of x - c_i, collided, written to
/// slot i of x + c_i. Each node reads and writes the same nine locations.
template <class Real>
void d2q9_bgk_aa_odd(d2q9_populations<Real>& lattice, Real omega) {
  const std::size_t nx = lattice.nx, ny = lattice.ny, s = lattice.stride;
  Real* const f = lattice.f.data();
  for (std::size_t y = 0; y < ny; ++y) {
    const std::size_t ym = (y == 0 ? ny - 1 : y - 1) * nx, y0 = y * nx, yp = (y + 1 == ny ? 0 : y + 1) * nx;
    // The location each slot row is read and written at (rows as in the comment above).
    Real* __restrict__ r0 = f + 0 * s + y0;  // rest: (x, y)
    Real* __restrict__ r1 = f + 1 * s + y0;  // E writes (x+1, y); W reads it
    Real* __restrict__ r3 = f + 3 * s + y0;  // W writes (x-1, y); E reads it
    Real* __restrict__ r2 = f + 2 * s + yp;  // N writes (x, y+1); S reads it
    Real* __restrict__ r4 = f + 4 * s + ym;  // S writes (x, y-1); N reads it
    Real* __restrict__ r5 = f + 5 * s + yp;  // NE writes (x+1, y+1); SW reads it
    Real* __restrict__ r7 = f + 7 * s + ym;  // SW writes (x-1, y-1); NE reads it
    Real* __restrict__ r6 = f + 6 * s + yp;  // NW writes (x-1, y+1); SE reads it
    Real* __restrict__ r8 = f + 8 * s + ym;  // SE writes (x+1, y-1); NW reads it
    const auto node = [=](std::size_t x, std::size_t xm, std::size_t xp) __attribute__((always_inline)) {
      Real f0 = r0[x], f1 = r3[xm], f2 = r4[x], f3 = r1[xp], f4 = r2[x];
      Real f5 = r7[xm], f6 = r8[xp], f7 = r5[xp], f8 = r6[xm];
      d2q9_bgk(f0, f1, f2, f3, f4, f5, f6, f7, f8, omega);
      r0[x] = f0, r1[xp] = f1, r2[x] = f2, r3[xm] = f3, r4[x] = f4;
      r5[xp] = f5, r6[xm] = f6, r7[xm] = f7, r8[xp] = f8;
    };
    node(0, nx - 1, 1);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the nine rows are distinct arrays: no dependence between nodes
#endif
    for (std::size_t x = 1; x + 1 < nx; ++x) node(x, x - 1, x + 1);
    node(nx - 1, nx - 2, 0);
  }
}

// ---- D3Q19: the same two schemes, written with the direction table and unrolled loops ---------

/// The direction order of mrfluid::D3Q19: rest; the six axis directions in opposite pairs; the
/// twelve face diagonals in opposite pairs.
inline constexpr int d3q19_c[19][3] = {{0, 0, 0},  {1, 0, 0},   {-1, 0, 0},  {0, 1, 0},   {0, -1, 0},
                                       {0, 0, 1},  {0, 0, -1},  {1, 1, 0},   {-1, -1, 0}, {1, -1, 0},
                                       {-1, 1, 0}, {1, 0, 1},   {-1, 0, -1}, {1, 0, -1},  {-1, 0, 1},
                                       {0, 1, 1},  {0, -1, -1}, {0, 1, -1},  {0, -1, 1}};
inline constexpr int d3q19_opposite[19] = {0, 2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17};

/// Structure-of-arrays D3Q19 populations, node (x, y, z) at x + nx (y + ny z), padded stride.
template <class Real>
struct d3q19_populations {
  std::size_t nx, ny, nz, stride;
  std::vector<Real, cache_aligned_allocator<Real>> f;

  /// stride = nodes rounded up to whole cache lines plus pad_lines cache lines (as the library).
  d3q19_populations(std::size_t nx_, std::size_t ny_, std::size_t nz_, std::size_t pad_lines = 3)
      : nx(nx_), ny(ny_), nz(nz_), stride(padded(nx_ * ny_ * nz_, pad_lines)), f(19 * stride, Real(0)) {}

  static std::size_t padded(std::size_t nodes, std::size_t pad_lines) {
    constexpr std::size_t per_line = 64 / sizeof(Real);
    return (nodes + per_line - 1) / per_line * per_line + pad_lines * per_line;
  }
  Real& operator()(int i, std::size_t x, std::size_t y, std::size_t z) {
    return f[static_cast<std::size_t>(i) * stride + x + nx * (y + ny * z)];
  }
  const Real& operator()(int i, std::size_t x, std::size_t y, std::size_t z) const {
    return f[static_cast<std::size_t>(i) * stride + x + nx * (y + ny * z)];
  }
  static Real weight(int i) {
    return i == 0 ? Real(1) / Real(3) : (i < 7 ? Real(1) / Real(18) : Real(1) / Real(36));
  }
  static Real equilibrium(int i, Real rho, Real ux, Real uy, Real uz) {
    const Real cu = Real(d3q19_c[i][0]) * ux + Real(d3q19_c[i][1]) * uy + Real(d3q19_c[i][2]) * uz;
    return weight(i) * rho *
           (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - Real(1.5) * (ux * ux + uy * uy + uz * uz));
  }
};

/// BGK collision of one D3Q19 node (the loops over the 19 directions unroll; c_i folds).
template <class Real>
__attribute__((always_inline)) inline void d3q19_bgk(Real (&f)[19], Real omega) {
  Real rho(0), jx(0), jy(0), jz(0);
#pragma GCC unroll 19
  for (int i = 0; i < 19; ++i) {
    rho += f[i];
    jx += Real(d3q19_c[i][0]) * f[i];
    jy += Real(d3q19_c[i][1]) * f[i];
    jz += Real(d3q19_c[i][2]) * f[i];
  }
  const Real inv = Real(1) / rho;
  const Real ux = jx * inv, uy = jy * inv, uz = jz * inv;
  const Real one = Real(1) - Real(1.5) * (ux * ux + uy * uy + uz * uz);
#pragma GCC unroll 19
  for (int i = 0; i < 19; ++i) {
    const Real w = i == 0 ? Real(1) / Real(3) : (i < 7 ? Real(1) / Real(18) : Real(1) / Real(36));
    const Real cu =
        Real(3) * (Real(d3q19_c[i][0]) * ux + Real(d3q19_c[i][1]) * uy + Real(d3q19_c[i][2]) * uz);
    f[i] += omega * (w * rho * (one + cu + Real(0.5) * cu * cu) - f[i]);
  }
}

namespace detail {
/// The row (y, z) shifted by (dy, dz) on the periodic grid, as a node offset.
inline std::size_t row_offset(std::size_t y, std::size_t z, int dy, int dz, std::size_t nx, std::size_t ny,
                              std::size_t nz) {
  const std::size_t ys = (y + ny + static_cast<std::size_t>(dy + 1) - 1) % ny;
  const std::size_t zs = (z + nz + static_cast<std::size_t>(dz + 1) - 1) % nz;
  return nx * (ys + ny * zs);
}
inline std::size_t wrap_x(std::size_t x, int dx, std::size_t nx) {
  return (x + nx + static_cast<std::size_t>(dx + 1) - 1) % nx;
}
}  // namespace detail

/// One fused stream (pull) + collide step, D3Q19, from src to dst.
template <class Real>
void d3q19_bgk_pull(const d3q19_populations<Real>& src, d3q19_populations<Real>& dst, Real omega) {
  const std::size_t nx = src.nx, ny = src.ny, nz = src.nz, s = src.stride;
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y) {
      const Real* in[19];
      Real* out[19];
      for (int i = 0; i < 19; ++i) {
        in[i] = src.f.data() + std::size_t(i) * s +
                detail::row_offset(y, z, -d3q19_c[i][1], -d3q19_c[i][2], nx, ny, nz);
        out[i] = dst.f.data() + std::size_t(i) * s + nx * (y + ny * z);
      }
      const auto node = [&](std::size_t x, bool wrap) __attribute__((always_inline)) {
        Real f[19];
#pragma GCC unroll 19
        for (int i = 0; i < 19; ++i)
          f[i] = in[i][wrap ? detail::wrap_x(x, -d3q19_c[i][0], nx) : x - std::size_t(d3q19_c[i][0])];
        d3q19_bgk(f, omega);
#pragma GCC unroll 19
        for (int i = 0; i < 19; ++i) out[i][x] = f[i];
      };
      node(0, true);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the 38 rows are distinct arrays: no dependence between nodes
#endif
      for (std::size_t x = 1; x + 1 < nx; ++x) node(x, false);
      node(nx - 1, true);
    }
}

/// AA pattern, D3Q19, even step: collide in place, population i stored in slot opposite(i).
template <class Real>
void d3q19_bgk_aa_even(d3q19_populations<Real>& lattice, Real omega) {
  const std::size_t n = lattice.nx * lattice.ny * lattice.nz, s = lattice.stride;
  Real* p[19];
  for (int i = 0; i < 19; ++i) p[i] = lattice.f.data() + std::size_t(i) * s;
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the 19 arrays are distinct: no dependence between nodes
#endif
  for (std::size_t k = 0; k < n; ++k) {
    Real f[19];
#pragma GCC unroll 19
    for (int i = 0; i < 19; ++i) f[i] = p[i][k];
    d3q19_bgk(f, omega);
#pragma GCC unroll 19
    for (int i = 0; i < 19; ++i) p[d3q19_opposite[i]][k] = f[i];
  }
}

/// AA pattern, D3Q19, odd step: population i read from slot opposite(i) of x - c_i, collided,
/// written to slot i of x + c_i.
template <class Real>
void d3q19_bgk_aa_odd(d3q19_populations<Real>& lattice, Real omega) {
  const std::size_t nx = lattice.nx, ny = lattice.ny, nz = lattice.nz, s = lattice.stride;
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y) {
      Real* in[19];
      Real* out[19];
      for (int i = 0; i < 19; ++i) {
        in[i] = lattice.f.data() + std::size_t(d3q19_opposite[i]) * s +
                detail::row_offset(y, z, -d3q19_c[i][1], -d3q19_c[i][2], nx, ny, nz);
        out[i] = lattice.f.data() + std::size_t(i) * s +
                 detail::row_offset(y, z, d3q19_c[i][1], d3q19_c[i][2], nx, ny, nz);
      }
      const auto node = [&](std::size_t x, bool wrap) __attribute__((always_inline)) {
        Real f[19];
#pragma GCC unroll 19
        for (int i = 0; i < 19; ++i)
          f[i] = in[i][wrap ? detail::wrap_x(x, -d3q19_c[i][0], nx) : x - std::size_t(d3q19_c[i][0])];
        d3q19_bgk(f, omega);
#pragma GCC unroll 19
        for (int i = 0; i < 19; ++i)
          out[i][wrap ? detail::wrap_x(x, d3q19_c[i][0], nx) : x + std::size_t(d3q19_c[i][0])] = f[i];
      };
      node(0, true);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // each node reads and writes only its own 19 locations
#endif
      for (std::size_t x = 1; x + 1 < nx; ++x) node(x, false);
      node(nx - 1, true);
    }
}

}  // namespace mrfluid::bench::reference
