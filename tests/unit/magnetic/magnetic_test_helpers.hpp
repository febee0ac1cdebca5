// Helpers shared by the magnetic tests: random non-overlapping packings, pair lists, and the
// dense reference matrix of the mutual system built independently of dipole_system.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "mrfluid/core/box.hpp"
#include "mrfluid/core/particles.hpp"
#include "mrfluid/dem/cell_list.hpp"

namespace mrfluid::test {

/// Random sequential addition of n spheres of radius R (gap >= gap_min) in a periodic box.
template <int Dim>
particle_set<Dim> random_packing(const periodic_box<Dim>& box, std::size_t n, double R, unsigned seed,
                                 double gap_min = 0.0) {
  particle_set<Dim> p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t tries = 0;
  while (p.size() < n) {
    if (++tries > 1000000) throw std::runtime_error("random_packing: too dense");
    Eigen::Matrix<double, Dim, 1> x;
    for (int a = 0; a < Dim; ++a) x[a] = box.lower()[a] + u(rng) * box.length()[a];
    bool ok = true;
    for (std::size_t k = 0; k < p.size() && ok; ++k)
      ok = box.minimum_image(p.position[k], x).norm() >= 2 * R + gap_min;
    if (ok) p.add(x, R, 7000.0);
  }
  return p;
}

template <int Dim>
std::vector<index_pair> pairs_within(const periodic_box<Dim>& box, const particle_set<Dim>& p, double range) {
  cell_list<Dim> cl(box, range);
  return cl.find_pairs(p.position);
}

/// The dense scaled system A = diag(1/C_p) - T (Dim N x Dim N), from scratch.
template <int Dim>
Eigen::MatrixXd dense_system(const periodic_box<Dim>& box, const particle_set<Dim>& p, double cp, double rc) {
  const auto n = static_cast<Eigen::Index>(p.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(Dim * n, Dim * n) / cp;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) continue;
      const Eigen::Matrix<double, Dim, 1> d = box.minimum_image(p.position[i], p.position[j]);
      const double r = d.norm();
      if (r >= rc) continue;
      const Eigen::Matrix<double, Dim, 1> e = d / r;
      const Eigen::Matrix<double, Dim, Dim> T =
          (3.0 * e * e.transpose() - Eigen::Matrix<double, Dim, Dim>::Identity()) /
          (4 * std::numbers::pi * r * r * r);
      A.block<Dim, Dim>(Dim * i, Dim * j) -= T;
    }
  }
  return A;
}

template <int Dim>
std::vector<Eigen::Matrix<double, Dim, 1>> dense_moments(const periodic_box<Dim>& box,
                                                         const particle_set<Dim>& p, double cp, double rc,
                                                         const Eigen::Matrix<double, Dim, 1>& H0) {
  const Eigen::MatrixXd A = dense_system(box, p, cp, rc);
  Eigen::VectorXd b(A.rows());
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(p.size()); ++i) b.segment<Dim>(Dim * i) = H0;
  const Eigen::VectorXd m = A.partialPivLu().solve(b);
  std::vector<Eigen::Matrix<double, Dim, 1>> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = m.segment<Dim>(Dim * static_cast<Eigen::Index>(i));
  return out;
}

}  // namespace mrfluid::test
