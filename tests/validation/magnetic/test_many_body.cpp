// Many-body error of the pairwise magnetic models on short chains, against the exact collinear
// N-sphere multipole solution (collinear_spheres.hpp). Prints the error table quoted in
// docs/two_sphere.md ("Many-body error"); asserts the orderings that table shows.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "mrfluid/magnetic/collinear_spheres.hpp"
#include "mrfluid/magnetic/cutoff_tabulated.hpp"
#include "mrfluid/magnetic/fixed_dipole.hpp"
#include "mrfluid/magnetic/mutual_dipole.hpp"
#include "mrfluid/magnetic/two_sphere.hpp"

using namespace mrfluid;
using V3 = Eigen::Vector3d;

namespace {
constexpr double pi = std::numbers::pi;
constexpr double mu0 = 4e-7 * pi;
constexpr double a = 1.0;    // the models are scale-free; unit radius keeps the forces readable
constexpr double rc = 12.0;  // every pair of the chains interacts (no truncation error mixed in)

magnetic_properties<3> props(double mu_r, double psi) {
  magnetic_properties<3> mp;
  mp.mu_f = mu0;
  mp.mu_p = mu_r * mu0;
  mp.H0 = V3(std::sin(psi), 0, std::cos(psi));
  return mp;
}

// The default two-sphere table of mu_r, built once for the whole program (two test cases use
// the same three; a build is seconds).
const two_sphere_table& table_for(double mu_r) {
  static std::map<double, two_sphere_table> built;
  auto it = built.find(mu_r);
  if (it == built.end())
    it = built.emplace(mu_r, two_sphere_table::build(mu_r, two_sphere_table_params{})).first;
  return it->second;
}

std::vector<index_pair> all_pairs(std::size_t n) {
  std::vector<index_pair> p;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) p.push_back({i, j});
  return p;
}

template <class Model>
std::vector<V3> model_forces(Model& m, const std::vector<double>& z) {
  particle_set<3> p;
  for (double zi : z) p.add(V3(0, 0, zi * a), a, 1.0);
  const periodic_box<3> box(V3::Constant(-100), V3::Constant(100), {});
  const auto pairs = all_pairs(z.size());
  m.update_moments(p, box, pairs);
  m.accumulate_forces(p, box, pairs);
  return p.force;
}

// largest force error over the spheres, relative to the largest exact force of the chain
double error(const std::vector<V3>& f, const std::vector<V3>& exact) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    num = std::max(num, (f[i] - exact[i]).norm());
    den = std::max(den, exact[i].norm());
  }
  return num / den;
}

struct errors {
  double fixed, mutual, tab, tab_mutual;
};

errors chain_errors(double mu_r, const two_sphere_table& table, const std::vector<double>& z, double psi) {
  const collinear_result ex = collinear_sphere_solver(mu_r).solve(z);
  std::vector<V3> exact(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) exact[i] = mu0 * ex.force(i, psi);  // mu_f H0^2 a^2, H0 = 1
  const magnetic_properties<3> mp = props(mu_r, psi);
  fixed_dipole<3> fd({mp, 4.0, rc});
  typename mutual_dipole<3>::params mpp;
  mpp.magnetic = mp;
  mpp.cutoff = rc;
  gauss_seidel gs;
  gs.prm.tolerance = 1e-12;
  mutual_dipole<3> md(mpp, gs);
  typename cutoff_tabulated<3>::params tp;
  tp.magnetic = mp;
  tp.cutoff = rc;
  cutoff_tabulated<3> tf(tp, table);
  typename cutoff_tabulated<3, double, mutual_moments<>>::params tmp;
  tmp.magnetic = mp;
  tmp.cutoff = rc;
  cutoff_tabulated<3, double, mutual_moments<>> tm(tmp, table);
  return {error(model_forces(fd, z), exact), error(model_forces(md, z), exact),
          error(model_forces(tf, z), exact), error(model_forces(tm, z), exact)};
}
}  // namespace

TEST_CASE("collinear_spheres: two spheres reproduce the two-sphere solver") {
  // The general (unreduced) system with both translation directions must give the mirror-reduced
  // solver's factors; both converge to 1e-10, so 1e-9 relative.
  for (double mu_r : {10.0, 2000.0}) {
    const two_sphere_solver s(mu_r);
    const collinear_sphere_solver c(mu_r);
    for (double d : {2.01, 2.1, 3.0}) {
      const two_sphere_result r = s.solve(d);
      const collinear_result q = c.solve({0.0, d});
      const double m0 = 4 * pi * s.beta(), pref = 3 * m0 * m0 / (4 * pi * std::pow(d, 4));
      CHECK(-q.fz_par[1] / (2 * pref) == doctest::Approx(r.f_par).epsilon(1e-9));
      CHECK(q.fz_perp[1] / pref == doctest::Approx(r.f_perp).epsilon(1e-9));
      CHECK(q.fx[1] / (2 * pref) == doctest::Approx(r.f_gamma).epsilon(1e-9));
      CHECK(q.m_par[0] == doctest::Approx(r.m_par).epsilon(1e-9));
      CHECK(q.fz_par[0] == doctest::Approx(-q.fz_par[1]).epsilon(1e-12));  // action = reaction
    }
  }
  // a symmetric three-chain: no net force on the middle sphere, end moments below the middle one
  const collinear_result q = collinear_sphere_solver(2000.0).solve({0.0, 2.1, 4.2});
  CHECK(std::abs(q.fz_par[1]) < 1e-10 * std::abs(q.fz_par[0]));
  CHECK(q.m_par[1] > q.m_par[0]);
  CHECK(q.fz_par[0] + q.fz_par[1] + q.fz_par[2] == doctest::Approx(0.0).scale(q.fz_par[0]).epsilon(1e-10));
}

TEST_CASE("two_sphere_table: interpolation error below 0.1 % from touching for mu_r = 2, 5, 100, 2000") {
  // The goal (0.1 % everywhere on [0, r_t]) on the midpoint in u = ln(gap + eps) of every
  // interval (where a cubic Hermite error peaks), touching node included, all five columns.
  // Measured 3.4e-7, 6.4e-7, 9.9e-7, 3.2e-6; asserted 1e-5 (two orders inside the goal).
  for (double mu_r : {2.0, 5.0, 100.0, 2000.0}) {
    const two_sphere_table& t = table_for(mu_r);
    const two_sphere_solver s(mu_r);
    const double eps = t.parameters().gap_offset;
    double worst = 0;
    for (int i = 0; i + 1 < t.nodes(); ++i) {
      const double d = 2 - eps + std::sqrt((t.node_d(i) - 2 + eps) * (t.node_d(i + 1) - 2 + eps));
      const two_sphere_result r = s.solve(d);
      const two_sphere_factors f = t(d);
      for (double e : {f.f_par / r.f_par, f.f_perp / r.f_perp, f.f_gamma / r.f_gamma, f.m_par / r.m_par,
                       f.m_perp / r.m_perp})
        worst = std::max(worst, std::abs(e - 1));
    }
    MESSAGE("mu_r = " << mu_r << ": " << t.nodes() << " nodes, eps = " << eps
                      << ", largest interpolation error " << worst << ", terms at touching "
                      << t.node_multipoles(0));
    CHECK(worst < 1e-5);
    CHECK(t(2.0).f_par == doctest::Approx(s.solve(2.0).f_par).epsilon(1e-14));
  }
}

TEST_CASE("two_sphere: touching values against independent references at mu_r = 100 and 2000") {
  // mu_r = 100: the multipole series at contact (d = 2 + 1e-13) with L = 1600 (it converges
  // slowly there: 1.5e-4 at L = 800, 4e-7 at 1600) against the bispherical touching value:
  // measured 4.1e-7 (f_par; the others < 1e-8): 1e-6.
  {
    const two_sphere_solver s(100.0);
    const two_sphere_result t = s.solve(2.0), m = s.solve_fixed(2.0 + 1e-13, 1600);
    CHECK(std::abs(m.f_par / t.f_par - 1) < 1e-6);
    CHECK(std::abs(m.f_perp / t.f_perp - 1) < 1e-8);
    CHECK(std::abs(m.m_par / t.m_par - 1) < 1e-8);
    CHECK(std::abs(m.m_perp / t.m_perp - 1) < 1e-8);
  }
  // mu_r = 2000: reference values from the energy derivative in __float128 (forward mode, the same
  // recurrence, no midplane stress; scripts/two_sphere_quad_reference.cpp): f_par = 24944.256814
  // at gap 1e-9 and 24974.5079068 at 1e-10, m_par = 2.01251953258 at 1e-9; their linear
  // extrapolation to contact is 24977.8691. Measured: 1e-9 relative at 1e-9 a (asserted 1e-7), and
  // touching 5.4e-7 from the extrapolated reference, whose own error (O((gap mu^2)^2)) is ~1e-6:
  // 5e-6 asserted.
  {
    const two_sphere_solver s(2000.0);
    const two_sphere_result b = s.solve_bispherical(1e-9);
    CHECK(std::abs(b.f_par / 24944.256814 - 1) < 1e-7);
    CHECK(std::abs(b.m_par / 2.01251953258 - 1) < 1e-9);
    const double touching_ref = 24974.5079068 + (24974.5079068 - 24944.256814) / 9;
    const two_sphere_result t = s.solve(2.0);
    CHECK(std::abs(t.f_par / touching_ref - 1) < 5e-6);
    MESSAGE("mu_r = 2000 touching: f_par = " << t.f_par << " (reference " << touching_ref
                                             << "), f_perp = " << t.f_perp << ", m_par = " << t.m_par
                                             << ", m_perp = " << t.m_perp);
  }
}

TEST_CASE("many-body error of the pairwise models on short chains") {
  std::printf("\n| mu_r | chain | gap/a | field | fixed | mutual | tabulated | tabulated+mutual |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (double mu_r : {5.0, 100.0, 2000.0}) {
    const two_sphere_table& table = table_for(mu_r);
    for (int n : {3, 5}) {
      for (double gap : {0.01, 0.1, 0.5}) {
        std::vector<double> z;
        for (int i = 0; i < n; ++i) z.push_back(i * (2 + gap));
        for (double psi : {0.0, pi / 4, pi / 2}) {
          const errors e = chain_errors(mu_r, table, z, psi);
          const char* fld = psi == 0.0 ? "along" : (psi < 1 ? "45 deg" : "across");
          std::printf("| %g | %d | %g | %s | %.3g | %.3g | %.3g | %.3g |\n", mu_r, n, gap, fld, e.fixed,
                      e.mutual, e.tab, e.tab_mutual);
          // near contact along the field the exact near field dominates: both tabulated variants
          // beat both point-dipole models (the point-dipole error there is tens of per cent or more)
          if (gap <= 0.1 && psi == 0.0) {
            CHECK(e.tab < e.mutual);
            CHECK(e.tab_mutual < e.mutual);
            CHECK(e.tab < e.fixed);
          }
        }
      }
    }
  }
}
