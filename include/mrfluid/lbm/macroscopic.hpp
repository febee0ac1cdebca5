// Macroscopic fields (seed Eq. 3.7): density rho = sum_i f_i and velocity, with the Guo shift,
// u = (sum_i f_i c_i + F/2) / rho. Fields are contiguous, x fastest (index x + nx (y + ny z)), the
// layout io/vtk.hpp writes directly: img.add_scalar("density", m.rho); img.add_vector("velocity", m.u[0],
// m.u[1]).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "mrfluid/concepts/lattice.hpp"
#include "mrfluid/config.hpp"
#include "mrfluid/lattice/unroll.hpp"

namespace mrfluid {

/// rho and momentum sum_i f_i c_i of one node's populations.
template <Lattice L, class Real>
MRFLUID_ALWAYS_INLINE constexpr void moments(const std::array<Real, static_cast<std::size_t>(L::q)>& f,
                                             Real& rho,
                                             std::array<Real, static_cast<std::size_t>(L::d)>& j) noexcept {
  rho = sum_start<Real>;
  j.fill(sum_start<Real>);
  unroll<static_cast<std::size_t>(L::q)>([&](auto i) {
    rho += f[i];
    unroll<static_cast<std::size_t>(L::d)>([&](auto a) {
      constexpr int ca = L::c[i][a];
      if constexpr (ca == 1) j[a] += f[i];
      if constexpr (ca == -1) j[a] -= f[i];
    });
  });
}

template <int D, class Real>
struct macroscopic_field {
  std::array<std::size_t, D> extent{};
  std::vector<Real> rho;               ///< density per node
  std::array<std::vector<Real>, D> u;  ///< velocity components per node
  [[nodiscard]] std::size_t index(std::size_t x, std::size_t y, std::size_t z = 0) const noexcept {
    if constexpr (D == 2) {
      return x + extent[0] * y;
    } else {
      return x + extent[0] * (y + extent[1] * z);
    }
  }
};

}  // namespace mrfluid
