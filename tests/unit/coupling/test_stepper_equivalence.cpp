// The coupled stepper adds nothing to a scene's components: with no particles it is the plain
// fluid solver, with no fluid lattice the DEM core (plus the magnetic model it is given), bit for
// bit (exact equality, no tolerance: the same operations in the same order).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/magnetic/cutoff_tabulated.hpp>
#include <mrfluid/magnetic/fixed_dipole.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <mrfluid/observe/progress.hpp>
#include <random>
#include <string>

#include "dem_phases.hpp"

using namespace mrfluid;
using V2 = Eigen::Vector2d;

namespace {

fluid_params<2, double> couette_params() {
  fluid_params<2, double> p;
  p.extent = {24, 12};
  p.tau = 0.8;
  p.boundary[1].walls = true;
  p.boundary[1].upper_velocity = {0.02, 0.0};
  p.body_force = {1e-6, 0.0};
  return p;
}

particle_set<2> random_particles(std::size_t n, double L, double R, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, L);
  particle_set<2> p;
  const periodic_box<2> box(V2(0, 0), V2(L, L), {true, true});
  while (p.size() < n) {
    const V2 x(u(rng), u(rng));
    bool ok = true;
    for (std::size_t k = 0; k < p.size() && ok; ++k)
      ok = box.minimum_image(p.position[k], x).norm() > 2.2 * R;
    if (ok) p.add(x, R, 7000.0);
  }
  return p;
}

}  // namespace

TEST_CASE("stepper without particles equals lattice_fluid bit for bit") {
  using fluid = lattice_fluid<D2Q9, bgk, double>;
  fluid plain(couette_params());
  coupled_stepper<D2Q9, bgk, no_particles, no_magnetism, no_integrator, no_hydrodynamics> stepper{
      fluid(couette_params())};
  for (int s = 0; s < 300; ++s) {
    plain.step();
    stepper.step();
  }
  for (std::size_t y = 0; y < 12; ++y)
    for (std::size_t x = 0; x < 24; ++x) {
      const auto a = plain.at({x, y});
      const auto b = stepper.fluid().at({x, y});
      REQUIRE(a.rho == b.rho);
      REQUIRE(a.u[0] == b.u[0]);
      REQUIRE(a.u[1] == b.u[1]);
    }
  CHECK(stepper.steps() == 300);
}

// Drives dem_system's phases by hand with `magnet` and its own neighbour list, the contact pairs
// filtered from it (as a hand-written loop following the stepper's schedule would), and the
// stepper without a lattice, and requires bit-identical states.
template <class Magnet, class Integ = central_difference>
coupled_stepper<no_lattice<2>, no_collision, hertz<double>, Magnet, Integ, no_hydrodynamics>
compare_with_hand_driven(const Magnet& magnet, const particle_set<2>& particles, const periodic_box<2>& box,
                         int steps, Integ integrator = {}) {
  const double R = particles.radius[0], dt = 2e-9;
  const hertz<double> law({2e6, 0.29});
  using dem_t = dem_system<2, hertz<double>, Integ>;
  typename dem_t::params dp;
  dp.allow_above_critical_time_step = true;  // the comparison needs the same steps, not accuracy
  dem_t reference(particles, box, law, integrator, dp);
  Magnet model = magnet;
  verlet_list<2> pairs(box, model.cutoff(particles), 0.25 * R);
  coupled_stepper<no_lattice<2>, no_collision, hertz<double>, Magnet, Integ, no_hydrodynamics> stepper(
      dem_t(particles, box, law, integrator, dp), magnet, {}, dt);
  auto magnetic = [&](particle_set<2>& q) {
    (void)model.update_moments(q, reference.box(), pairs.pairs());
    model.accumulate_forces(q, reference.box(), pairs.pairs());
  };
  for (int s = 0; s < steps; ++s) {
    if constexpr (dem_t::substeps_contacts) {  // the contacts keep their own list (lookahead)
      test::step_with(reference, dt, [&](particle_set<2>& q) {
        pairs.update(q.position);
        magnetic(q);
      });
    } else {  // the contact pairs filtered from the magnetic list, updated first
      auto& q = reference.particles();
      const auto contacts_and_magnetism = [&] {
        pairs.update(q.position);
        reference.evaluate_contacts_from(pairs);
        magnetic(q);
      };
      if (!reference.forces_ready()) {
        contacts_and_magnetism();
        reference.complete_initial_forces();
      }
      reference.advance(dt);
      contacts_and_magnetism();
      reference.finish_step(dt);
    }
    stepper.step();
  }
  if constexpr (!dem_t::substeps_contacts) {
    // the contact list followed the magnetic one: rebuilt with it, never searched on its own
    CHECK(stepper.dem().neighbours().rebuilds() == stepper.magnetism().pairs().rebuilds());
    CHECK(stepper.magnetism().pairs().rebuilds() >= 1);
  }
  for (std::size_t i = 0; i < particles.size(); ++i) {
    REQUIRE(reference.particles().position[i] == stepper.particles().position[i]);
    REQUIRE(reference.particles().velocity[i] == stepper.particles().velocity[i]);
    REQUIRE(reference.particles().force[i] == stepper.particles().force[i]);
    REQUIRE(reference.particles().moment[i] == stepper.particles().moment[i]);
  }
  CHECK(stepper.time() == doctest::Approx(steps * dt));
  return stepper;
}

TEST_CASE("stepper without a fluid lattice equals dem_system + the magnetic model bit for bit") {
  const double R = 1.5e-6, L = 60e-6;
  const periodic_box<2> box(V2(0, 0), V2(L, L), {true, true});
  const auto mp = magnetic_properties<2>::seed();
  const mutual_dipole<2> magnet({mp, 4.0, 0.0, on_failure::fall_back}, gauss_seidel{{1e-8, 200}});
  const auto stepper = compare_with_hand_driven(magnet, random_particles(40, L, R, 7), box, 200);
  CHECK(stepper.magnetic_iterations() > 0);
}

TEST_CASE("collision sub-stepping runs through the stepper: magnetism is the slow force, bit for bit") {
  // Attracting dipoles collide; their contacts take 8 sub-steps while the magnetic forces (the
  // stepper's particle forces) kick at the outer step, the same in the stepper as by hand.
  const double R = 1.5e-6, L = 60e-6;
  const periodic_box<2> box(V2(0, 0), V2(L, L), {true, true});
  const auto mp = magnetic_properties<2>::seed();
  const fixed_dipole<2> magnet({mp, 4.0, 0.0});
  // 16 pairs along the field, a gap of 0.002 R, closing at 0.06 m/s: they touch within ~30 steps
  particle_set<2> pairs;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      const V2 x((a + 0.5) * L / 4, (b + 0.5) * L / 4);
      pairs.add(x, R, 7000.0);
      pairs.add(x + V2(0, 2.002 * R), R, 7000.0);
      pairs.velocity[pairs.size() - 2] = V2(0, 0.03);
      pairs.velocity[pairs.size() - 1] = V2(0, -0.03);
    }
  const auto stepper = compare_with_hand_driven(magnet, pairs, box, 400, respa<velocity_verlet>(8));
  CHECK(stepper.dem().integrator().active_particles() > 0);  // the last step sub-stepped contacts
  CHECK(stepper.dem().contacts() > 0);  // chains formed: the contact sub-steps were exercised
}

TEST_CASE("observers are called every interval steps and record what they observe") {
  const double R = 1.5e-6, L = 40e-6;
  const periodic_box<2> box(V2(0, 0), V2(L, L), {true, true});
  auto particles = random_particles(20, L, R, 3);
  for (auto& v : particles.velocity) v = V2(1e-3, -2e-3);
  using dem_t = dem_system<2, hertz<double>, central_difference>;
  dem_t::params dp;
  dp.allow_above_critical_time_step = true;
  coupled_stepper<no_lattice<2>, no_collision, hertz<double>, no_magnetism, central_difference,
                  no_hydrodynamics>
      stepper(dem_t(particles, box, hertz<double>({2e6, 0.29}), central_difference{}, dp), {}, {}, 1e-9);
  kinetic_energy_observer ke{10, {}, {}};
  contact_count_observer contacts{25, {}, {}};
  stepper.run(100, ke, contacts);
  CHECK(ke.energy.size() == 11);  // step 0 and every 10th of 100
  CHECK(contacts.contacts.size() == 5);
  // Free particles without contacts keep their kinetic energy.
  CHECK(ke.energy.back() == doctest::Approx(ke.energy.front()).epsilon(1e-12));

  // CSV: a header with units, one row per call, every digit (the value read back is the same double)
  const auto path = std::filesystem::temp_directory_path() / "mrfluid_ke_observer.csv";
  ke.write_csv(path);
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  CHECK(header == "time_s,kinetic_energy_J");
  std::size_t rows = 0;
  double t = 0, e = 0;
  while (std::getline(in, row)) {
    std::sscanf(row.c_str(), "%lf,%lf", &t, &e);  // NOLINT: the test's own file
    CHECK(t == ke.time[rows]);
    CHECK(e == ke.energy[rows]);
    ++rows;
  }
  CHECK(rows == ke.time.size());

  // the progress hook: a line per call when every_seconds is 0+, with the step and the time
  std::FILE* log = std::tmpfile();
  REQUIRE(log);
  progress_observer<> progress{50, progress_meter("", 2e-7, {1e-9, log})};
  stepper.run(100, progress);  // steps 150 and 200 (the interval counts the stepper's steps)
  std::rewind(log);
  char line[256] = {};
  REQUIRE(std::fgets(line, sizeof line, log));
  CHECK(std::string(line).find("step 150, t = 1.5e-07 of 2e-07 s (75.0 %)") != std::string::npos);
  std::fclose(log);
}

TEST_CASE("the cutoff-tabulated model plugs into the stepper like the point-dipole models") {
  // mu_r = 5 and a coarse table keep the build cheap; the check is the plumbing, bit for bit
  // against dem_system driven by hand with the same model.
  const double R = 1.5e-6, L = 60e-6;
  const periodic_box<2> box(V2(0, 0), V2(L, L), {true, true});
  cutoff_tabulated<2>::params mp;
  mp.magnetic.mu_f = 4e-7 * std::numbers::pi;
  mp.magnetic.mu_p = 5 * mp.magnetic.mu_f;
  mp.magnetic.H0 = V2(0, 1.33e4);
  mp.table.gap_offset = 1e-2;
  mp.table.nodes = 16;
  const auto stepper =
      compare_with_hand_driven(cutoff_tabulated<2>(mp), random_particles(30, L, R, 11), box, 100);
  CHECK(stepper.particles().force[0].norm() > 0);
}
