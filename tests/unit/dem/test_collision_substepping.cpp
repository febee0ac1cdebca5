// Collision sub-stepping (the respa integrator) in dem_system: bad parameters, what it selects, restart bit
// for bit. The physics (energy, equivalence to plain velocity Verlet) is in
// tests/validation/dem/test_collision_substepping.cpp.
#include <doctest/doctest.h>

#include <filesystem>
#include <random>
#include <vector>

#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>
#include <mrfluid/io/checkpoint.hpp>

namespace {
using v2 = Eigen::Vector2d;
using rs_system = mrfluid::dem_system<2, mrfluid::hertz<>, mrfluid::respa<mrfluid::velocity_verlet>>;
using respa = mrfluid::respa<mrfluid::velocity_verlet>;
const mrfluid::hertz<> law({.youngs_modulus = 1e5, .poisson_ratio = 0.3});
const mrfluid::periodic_box<2> box(v2(0, 0), v2(40, 40), {true, true});

// 100 unit spheres on a jittered grid with random velocities: a dilute gas
mrfluid::particle_set<2> gas(unsigned seed = 3) {
  mrfluid::particle_set<2> p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b)
      p.add_with_mass(v2(4.0 * a + 2 + 0.5 * u(rng), 4.0 * b + 2 + 0.5 * u(rng)), 1.0, 1.0,
                      v2(u(rng), u(rng)));
  return p;
}

}  // namespace

TEST_CASE("collision sub-stepping: bad parameters are refused, naming them") {
  CHECK_THROWS_WITH_AS(rs_system(gas(), box, law, respa(0)), doctest::Contains("collision_substeps = 0"),
                       mrfluid::invalid_parameter);
  rs_system::params no_skin;
  no_skin.skin_fraction = 0;
  CHECK_THROWS_WITH_AS(rs_system(gas(), box, law, respa(4), no_skin), doctest::Contains("skin_fraction = 0"),
                       mrfluid::invalid_parameter);
  // respa around central_difference (no opening kick) does not compile: tests/failtest.
  // a step that carries a particle past a quarter of the skin cannot keep the list complete
  rs_system sys(gas(), box, law, respa(4));
  sys.particles().velocity[0] = v2(1e3, 0);
  sys.reset();
  CHECK_THROWS_WITH_AS(sys.step(sys.recommended_time_step()), doctest::Contains("quarter of the Verlet skin"),
                       mrfluid::invalid_parameter);
}

TEST_CASE("collision sub-stepping: only particles near a contact are sub-stepped") {
  rs_system::params prm;
  prm.skin_fraction = 0.5;  // room for the 4 dt_cr step below
  rs_system sys(gas(), box, law, respa(8), prm);
  const double dt = sys.recommended_time_step();
  std::size_t most = 0, total = 0;
  for (int s = 0; s < 2000; ++s) {
    sys.step(dt);
    most = std::max(most, sys.integrator().active_particles());
    total += sys.integrator().active_particles();
  }
  MESSAGE("dilute gas: at most " << most << " of 100 particles sub-stepped, mean "
                                 << static_cast<double>(total) / 2000);
  CHECK(most > 0);    // collisions happened and were sub-stepped
  CHECK(most < 100);  // but never the whole gas
  // the step limit applies to the sub-step: 4 dt_cr is fine with 8 sub-steps
  CHECK_NOTHROW(sys.step(4 * sys.critical_time_step()));
}

TEST_CASE("collision sub-stepping: a restart continues bit for bit") {
  const auto path = std::filesystem::temp_directory_path() / "mrfluid_test_substepping.ckpt";
  rs_system a(gas(), box, law, respa(8));
  const double dt = 4 * a.recommended_time_step();
  for (int s = 0; s < 300; ++s) a.step(dt);
  {
    mrfluid::checkpoint_writer w;
    a.save(w, "dem.");
    w.write(path);
  }
  rs_system b(gas(), box, law, respa(8));
  b.load(mrfluid::checkpoint_reader(path), "dem.");
  for (int s = 0; s < 300; ++s) a.step(dt), b.step(dt);
  CHECK(a.integrator().active_particles() == b.integrator().active_particles());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    CHECK(a.particles().position[i] == b.particles().position[i]);
    CHECK(a.particles().velocity[i] == b.particles().velocity[i]);
    CHECK(a.particles().force[i] == b.particles().force[i]);
  }
  std::filesystem::remove(path);
}
