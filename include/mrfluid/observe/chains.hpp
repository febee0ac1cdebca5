// Chain statistics of a particle configuration.
//
// Definition: two particles are in contact when their centre distance (minimum image) is below
// (R_i + R_j)(1 + contact_tolerance); a chain is a connected component of this contact graph with
// at least two particles. For each chain:
//   length      its number of particles;
//   orientation the angle in [0, 90] deg between the field and the chain's principal axis (the
//               eigenvector of the largest eigenvalue of the gyration tensor of its centres,
//               unwrapped across periodic edges along the contact tree);
//   spanning    whether it closes on itself through a periodic edge (percolates).
// Reported: number of chains, isolated particles, mean length, mean orientation (plain and
// weighted by length), the longest chain, the number spanning, and a chain label per particle
// (-1 for isolated particles).
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/index_pair.hpp"
#include "mrfluid/core/particles.hpp"

namespace mrfluid {

struct chain_statistics {
  std::size_t chains = 0;               ///< components with >= 2 particles
  std::size_t isolated = 0;             ///< particles in no contact
  std::size_t longest = 0;              ///< particles in the longest chain
  std::size_t spanning = 0;             ///< chains that percolate through a periodic edge
  double mean_length = 0;               ///< particles per chain
  double mean_orientation_deg = 0;      ///< mean angle chain axis / field, per chain
  double weighted_orientation_deg = 0;  ///< the same, weighted by chain length
  std::vector<int> label;               ///< chain index per particle, -1 if isolated
};

/// `pairs` must contain every pair closer than (R_i + R_j)(1 + contact_tolerance) (e.g. a cell
/// list with range 2 R_max (1 + tol), or the magnetic Verlet list).
template <int Dim, class Real>
chain_statistics find_chains(const particle_set<Dim, Real>& p, const periodic_box<Dim, Real>& box,
                             std::span<const index_pair> pairs, const Eigen::Matrix<Real, Dim, 1>& field,
                             Real contact_tolerance = Real(0.05)) {
  using vector = Eigen::Matrix<Real, Dim, 1>;
  const std::size_t n = p.size();
  // adjacency (CSR) of the contact graph
  std::vector<std::uint32_t> off(n + 1, 0), adj;
  std::vector<index_pair> contacts;
  for (const auto& pr : pairs) {
    const Real lim = (p.radius[pr.i] + p.radius[pr.j]) * (Real(1) + contact_tolerance);
    if (box.minimum_image(p.position[pr.i], p.position[pr.j]).squaredNorm() < lim * lim) {
      contacts.push_back(pr);
      ++off[pr.i + 1], ++off[pr.j + 1];
    }
  }
  for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  adj.resize(off[n]);
  std::vector<std::uint32_t> fill(off.begin(), off.end() - 1);
  for (const auto& c : contacts) adj[fill[c.i]++] = c.j, adj[fill[c.j]++] = c.i;

  chain_statistics s;
  s.label.assign(n, -1);
  std::vector<vector> unwrapped(n);
  std::vector<char> seen(n, 0);
  std::vector<std::uint32_t> queue, members;
  const vector f = field.normalized();
  double sum_angle = 0, sum_weighted = 0, sum_len = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    if (off[root] == off[root + 1]) {
      ++s.isolated;
      continue;
    }
    // breadth-first walk, unwrapping positions along the tree
    queue.assign(1, static_cast<std::uint32_t>(root));
    members.clear();
    unwrapped[root] = p.position[root];
    bool spans = false;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::uint32_t i = queue[q];
      members.push_back(i);
      for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
        const std::uint32_t j = adj[k];
        const vector d = box.minimum_image(p.position[i], p.position[j]);
        if (!seen[j]) {
          seen[j] = 1;
          unwrapped[j] = unwrapped[i] + d;
          queue.push_back(j);
        } else if ((unwrapped[j] - unwrapped[i] - d).norm() > p.radius[i]) {
          spans = true;  // the same particle reached at two different images
        }
      }
    }
    const int id = static_cast<int>(s.chains++);
    vector mean = vector::Zero();
    for (auto i : members) s.label[i] = id, mean += unwrapped[i];
    mean /= static_cast<Real>(members.size());
    Eigen::Matrix<Real, Dim, Dim> g = Eigen::Matrix<Real, Dim, Dim>::Zero();
    for (auto i : members) g += (unwrapped[i] - mean) * (unwrapped[i] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Real, Dim, Dim>> es(g);
    const vector axis = es.eigenvectors().col(Dim - 1);  // largest eigenvalue last
    const double c = std::min(1.0, std::abs(static_cast<double>(axis.dot(f))));
    const double angle = std::acos(c) * 180.0 / std::numbers::pi;
    const double len = static_cast<double>(members.size());
    sum_angle += angle, sum_weighted += angle * len, sum_len += len;
    s.longest = std::max(s.longest, members.size());
    if (spans) ++s.spanning;
  }
  if (s.chains > 0) {
    s.mean_length = sum_len / static_cast<double>(s.chains);
    s.mean_orientation_deg = sum_angle / static_cast<double>(s.chains);
    s.weighted_orientation_deg = sum_weighted / sum_len;
  }
  return s;
}

}  // namespace mrfluid
