// The truncation error of the cutoff r_c = 4 R (Eq. 2.21), measured against a much larger cutoff.
// These are measurements (printed, quoted in docs/magnetism.md); the checks only bound them loosely.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "../../unit/magnetic/magnetic_test_helpers.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"

using namespace mrfluid;
constexpr double pi = std::numbers::pi;

template <int Dim, class Model>
void forces(Model& model, particle_set<Dim>& p, const periodic_box<Dim>& box, double rc) {
  const auto pairs = test::pairs_within(box, p, rc);
  for (auto& m : p.moment) m.setZero();
  for (auto& f : p.force) f.setZero();
  model.update_moments(p, box, pairs);
  model.accumulate_forces(p, box, pairs);
}

template <int Dim>
void measure(double fraction, double L, double big, unsigned seed) {
  using vec = Eigen::Matrix<double, Dim, 1>;
  std::array<bool, Dim> per;
  per.fill(true);
  const periodic_box<Dim> box(vec::Zero(), vec::Constant(L), per);
  const double vp = Dim == 2 ? pi : 4.0 / 3.0 * pi;
  const auto n = static_cast<std::size_t>(fraction * std::pow(L, Dim) / vp);
  auto p0 = test::random_packing(box, n, 1.0, seed);
  magnetic_properties<Dim> mp;
  mp.mu_p = 2000 * mp.mu_f;
  mp.H0[Dim - 1] = 1.33e4;
  for (int kind = 0; kind < 2; ++kind) {
    double ef = 0, nf = 0, em = 0, nm = 0;
    auto a = p0, b = p0;
    if (kind == 0) {
      fixed_dipole<Dim> m4({mp, 4.0, 0.0}), mb({mp, big, 0.0});
      forces(m4, a, box, 4.0);
      forces(mb, b, box, big);
    } else {
      mutual_dipole<Dim> m4({mp, 4.0, 0.0, on_failure::throw_error}, gauss_seidel{{1e-10, 500}});
      mutual_dipole<Dim> mb({mp, big, 0.0, on_failure::throw_error}, gauss_seidel{{1e-10, 500}});
      forces(m4, a, box, 4.0);
      forces(mb, b, box, big);
    }
    for (std::size_t i = 0; i < n; ++i) {
      ef += (a.force[i] - b.force[i]).squaredNorm(), nf += b.force[i].squaredNorm();
      em += (a.moment[i] - b.moment[i]).squaredNorm(), nm += b.moment[i].squaredNorm();
    }
    const double rf = std::sqrt(ef / nf), rm = std::sqrt(em / nm);
    MESSAGE((kind ? "mutual" : "fixed ")
            << " " << Dim << "D phi=" << fraction << " N=" << n << ": r_c=4R vs " << big
            << "R: rms force error " << rf << ", rms moment error " << rm);
    CHECK(rf < 0.5);
    CHECK(rm < 0.5);
  }
}

TEST_CASE("cutoff truncation error, 4 R against a much larger cutoff (random packings)") {
  measure<2>(0.20, 80.0, 40.0, 21);
  measure<3>(0.20, 24.0, 12.0, 22);
}
