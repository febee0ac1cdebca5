// Stability: a step above the critical one is refused unless explicitly allowed; when allowed,
// the linear-contact problem blows up and the library reports it (instability_error with the
// step) instead of running on; below the critical step the same problem stays bounded.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include <mrfluid/dem/contact/linear_spring_dashpot.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

namespace {
using v2 = Eigen::Vector2d;
using law_t = mrfluid::linear_spring_dashpot<>;

// Two spheres in a periodic box that keep meeting head-on (through the periodic image too).
template <class Integ>
mrfluid::dem_system<2, law_t, Integ> make(bool allow, double max_overlap = 0.5) {
  mrfluid::particle_set<2> p;
  p.add_with_mass(v2(2.0, 5.0), 1.0, 1.0, v2(0.5, 0));
  p.add_with_mass(v2(6.0, 5.0), 1.0, 1.0, v2(-0.5, 0));
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(10, 10), {true, true});
  typename mrfluid::dem_system<2, law_t, Integ>::params prm;
  prm.allow_above_critical_time_step = allow;
  prm.max_overlap = max_overlap;
  return {p, box, law_t({.stiffness = 100.0}), Integ{}, prm};
}
}  // namespace

TEST_CASE_TEMPLATE("stability: dt above Eq. 2.10 is refused, and a forced blow-up is detected", Integ,
                   mrfluid::central_difference, mrfluid::velocity_verlet) {
  auto refuse = make<Integ>(false);
  const double dt_cr = refuse.critical_time_step();
  CHECK(dt_cr == doctest::Approx(2.0 / std::sqrt(100.0 / 0.5)));  // 2/ω, ω² = k/m*, m* = 1/2
  CHECK(refuse.recommended_time_step() == doctest::Approx(0.1 * dt_cr));
  CHECK_THROWS_WITH_AS(refuse.step(1.5 * dt_cr), doctest::Contains("exceeds the critical time step"),
                       mrfluid::invalid_parameter);

  // 0.5 dt_cr: stable (if inaccurate); the kinetic energy stays bounded over many collisions
  auto stable = make<Integ>(false);
  const double e0 = stable.kinetic_energy();
  double emax = 0;
  for (int s = 0; s < 20000; ++s) {
    stable.step(0.5 * dt_cr);
    emax = std::max(emax, stable.kinetic_energy());
  }
  MESSAGE("0.5 dt_cr: max KE / KE0 = " << emax / e0);
  CHECK(emax < 10 * e0);

  // 1.5 dt_cr, explicitly allowed: every collision pumps energy in; reported, not run on
  auto blow = make<Integ>(true);
  std::size_t reported = 0;
  std::string what;
  try {
    for (int s = 0; s < 20000; ++s) blow.step(1.5 * dt_cr);
  } catch (const mrfluid::instability_error& e) {
    reported = e.step();
    what = e.what();
  }
  MESSAGE("1.5 dt_cr: " << what);
  CHECK(reported > 0);
  CHECK(reported == blow.steps());
  CHECK(what.find("blow-up at step " + std::to_string(reported)) != std::string::npos);

  // the same with the overlap guard switched off: the kinetic-energy monitor catches the
  // unbounded growth (KE > 1e6 x the initial energy)
  auto blow2 = make<Integ>(true, 0.0);
  reported = 0;
  double ke_last = 0;
  try {
    for (int s = 0; s < 20000; ++s) {
      blow2.step(1.5 * dt_cr);
      ke_last = blow2.kinetic_energy();
    }
  } catch (const mrfluid::instability_error& e) {
    reported = e.step();
    what = e.what();
  }
  MESSAGE("1.5 dt_cr, energy monitor: " << what);
  CHECK(reported > 0);
  CHECK(what.find("kinetic energy") != std::string::npos);
  CHECK(ke_last < 1e6 * e0);  // it stopped at the first check above the limit
}

TEST_CASE("stability: non-finite state is reported with the step") {
  auto sys = make<mrfluid::velocity_verlet>(false);
  sys.step(0.01);
  sys.particles().velocity[1].x() = std::nan("");
  CHECK_THROWS_WITH_AS(sys.step(0.01), doctest::Contains("non-finite kinetic energy at step 2"),
                       mrfluid::instability_error);
}
