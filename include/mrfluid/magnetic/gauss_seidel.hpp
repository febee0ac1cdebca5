// Gauss-Seidel solver policy for the mutual dipole moments (seed Eq. 2.24).
//
// One sweep replaces every m_i by C_p,i [H0 + sum_j T_ij m_j] using the moments already updated
// in this sweep and the old ones for the rest, in one of two orders (`order`):
//   sweep_order::index     the particles in index order, the seed's Eq. 2.24 (default). The sweep
//                          is serial by nature, so the whole solve (the system's build, the residual,
//                          mutual_dipole's force pass) stays on the calling thread, whose cache holds
//                          the table (dipole_solve_kind::serial_sweep).
//   sweep_order::coloured  multicolour: colour 0's particles, then colour 1's, ... (dipole_system's
//                          greedy colouring). No two neighbours share a colour, so a colour's
//                          particles are updated at once on threads, with the result of the serial
//                          sweep in the same order. Costs the colouring and a less local sweep on
//                          one thread; the iteration counts and timings are in docs/performance.md.
// Either way 1 thread and N threads agree bit for bit. The first iterate is the moments passed
// in: the previous step's (warm start, as in the seed).
//
// Stopping rule: after each sweep the relative update ||m^{k+1} - m^k|| / ||m^{k+1}|| is
// compared with the tolerance; when it is below, the true relative residual ||b - A m|| / ||b||
// is computed and must be below the tolerance too (from the last update, half a pass:
// dipole_system::gauss_seidel_residual; detail::sweep_start::ends). The update sequence feeds
// the divergence monitor (solver_control): consecutive growth or blow-up stops the solve as
// `diverged`, the iteration limit as `stalled`; either is reported, never returned as converged.
// Convergence is guaranteed when A is symmetric positive definite.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "mrfluid/core/errors.hpp"
#include "mrfluid/core/parallel.hpp"

#include "mrfluid/magnetic/dipole_system.hpp"

namespace mrfluid {

/// The order of a Gauss-Seidel sweep (see above).
enum class sweep_order { index, coloured };

struct gauss_seidel {
  static constexpr const char* name = "gauss_seidel";
  using params = solver_control;
  params prm{};
  sweep_order order = sweep_order::index;

  [[nodiscard]] bool coloured() const noexcept { return order == sweep_order::coloured; }
  /// How the dipole system is to be built for this solver (mutual_dipole asks).
  [[nodiscard]] dipole_solve_kind solve_kind() const noexcept {
    return coloured() ? dipole_solve_kind::coloured : dipole_solve_kind::serial_sweep;
  }

  template <int Dim, class Real>
  solve_result solve(const dipole_system<Dim, Real>& sys, std::span<Eigen::Matrix<Real, Dim, 1>> m) {
    if (sys.inert()) return detail::solve_inert<Dim, Real>(m);  // mu_r = 1: m = 0 at once
    require(!coloured() || sys.coloured(), "gauss_seidel.order", "coloured",
            "needs a dipole system built with its colouring (dipole_solve_kind::coloured)");
    using vector = Eigen::Matrix<Real, Dim, 1>;
    detail::sweep_start st(prm, name, sys, std::span<const vector>(m.data(), m.size()));
    const auto dm = detail::solver_scratch<gauss_seidel, 0, Dim, Real>(sys.size());  // the last update
    const auto r = detail::solver_scratch<gauss_seidel, 1, Dim, Real>(coloured() ? 0 : sys.size());
    const auto confirm = [&] { return static_cast<double>(sys.gauss_seidel_residual(dm, r)); };
    const auto full = [&] { return static_cast<double>(sys.relative_residual(m)); };
    for (int k = 1;; ++k) {
      const std::array<Real, 2> sums = coloured() ? coloured_sweep(sys, m, dm) : index_sweep(sys, m, dm);
      if (st.ends(k, static_cast<double>(sums[0]), static_cast<double>(sums[1]), prm, confirm, full))
        return st.res;
    }
  }

 private:
  // One update of row i; returns |dm_i|^2 and |m_i|^2.
  template <int Dim, class Real>
  MRFLUID_ALWAYS_INLINE static std::array<Real, 2> update(const dipole_system<Dim, Real>& sys, std::size_t i,
                                                          Eigen::Matrix<Real, Dim, 1>* MRFLUID_RESTRICT mm,
                                                          Eigen::Matrix<Real, Dim, 1>* MRFLUID_RESTRICT dm) {
    const Eigen::Matrix<Real, Dim, 1> mi = sys.cp(i) * (sys.H0() + sys.secondary_field(i, mm));
    dm[i] = mi - mm[i];
    mm[i] = mi;
    return {dm[i].squaredNorm(), mi.squaredNorm()};
  }

  template <int Dim, class Real>
  static std::array<Real, 2> index_sweep(const dipole_system<Dim, Real>& sys,
                                         std::span<Eigen::Matrix<Real, Dim, 1>> m,
                                         std::span<Eigen::Matrix<Real, Dim, 1>> dm) {
    Real du2 = 0, m2 = 0;
    for (std::size_t i = 0; i < sys.size(); ++i) {
      const auto s = update(sys, i, m.data(), dm.data());
      du2 += s[0];
      m2 += s[1];
    }
    return {du2, m2};
  }

  // Colour by colour, each colour's fixed blocks of sum_block rows shared out among a team of
  // threads (a barrier between colours); the blocks' sums added in block order.
  template <int Dim, class Real>
  static std::array<Real, 2> coloured_sweep(const dipole_system<Dim, Real>& sys,
                                            std::span<Eigen::Matrix<Real, Dim, 1>> m,
                                            std::span<Eigen::Matrix<Real, Dim, 1>> dm) {
    thread_local std::vector<std::array<Real, 2>> partial_sums;  // per block: |dm|^2, |m|^2
    partial_sums.resize(sys.first_block(sys.colours()));
    std::array<Real, 2>* const partial =
        partial_sums.data();  // the caller's (the team's threads have their own)
    parallel_team(chunk_count(sys.size(), particles_per_chunk), [&](const team_member& me) noexcept {
      for (std::size_t c = 0; c < sys.colours(); ++c) {
        const auto rows = sys.colour_rows(c);
        const std::size_t blocks = sys.first_block(c + 1) - sys.first_block(c);
        for (std::size_t b = me.begin(blocks); b < me.end(blocks); ++b) {
          Real du2 = 0, m2 = 0;
          for (std::size_t q = b * sum_block; q < std::min(rows.size(), (b + 1) * sum_block); ++q) {
            const auto s = update(sys, rows[q], m.data(), dm.data());
            du2 += s[0];
            m2 += s[1];
          }
          partial[sys.first_block(c) + b] = {du2, m2};
        }
        me.barrier();  // the next colour reads these moments
      }
    });
    std::array<Real, 2> sums{0, 0};
    for (const auto& pb : partial_sums) sums[0] += pb[0], sums[1] += pb[1];
    return sums;
  }
};

}  // namespace mrfluid
