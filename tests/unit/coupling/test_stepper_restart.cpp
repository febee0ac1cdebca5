// Checkpoint and restart of the whole coupled state: a run saved at step k, restored into a
// freshly built stepper and continued, equals the uninterrupted run bit for bit (exact equality:
// any difference, even in the last bit, means some state was not saved).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <mrfluid/coupling/coupled_stepper.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/integrate/central_difference.hpp>
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <numbers>

using namespace mrfluid;
using V2 = Eigen::Vector2d;
namespace fs = std::filesystem;

namespace {
constexpr double h = 0.5e-6, tau = 0.75, nu = 1e-4, rho_f = 1000.0, R = 3 * h;
using psm_t = psm<bgk, psm_weighting::noble_torczynski, psm_solid::noble_torczynski>;
using fluid_t = lattice_fluid<D2Q9, psm_t, double>;
using dem_t = dem_system<2, hertz<double>, central_difference>;
using magnet_t = mutual_dipole<2>;
using stepper_t = coupled_stepper<D2Q9, psm_t, hertz<double>, magnet_t, central_difference, resolved_lattice>;

// A small sheared cell: 40 x 30 lattice, moving top wall, six magnetic particles near contact.
stepper_t make_scene() {
  const unit_converter units(h, tau, nu, rho_f);
  fluid_params<2, double> fp;
  fp.extent = {40, 30};
  fp.tau = tau;
  fp.boundary[1].walls = true;
  fp.boundary[1].upper_velocity = {0.01, 0.0};
  const double L = 40 * h, H = 30 * h;
  const periodic_box<2> box(V2(0, 0), V2(L, H), {true, false});
  particle_set<2> p;
  const V2 centres[] = {{5.1 * h, 8.0 * h},   {5.2 * h, 14.05 * h}, {17.0 * h, 15.0 * h},
                        {23.1 * h, 15.2 * h}, {30.0 * h, 22.0 * h}, {36.5 * h, 7.5 * h}};
  for (const V2& x : centres) p.add(x, R, 7000.0);
  // ~50 m/s (lattice velocity 0.02): each particle crosses half the skin of the magnetic list
  // (R/4; the contact list follows it) within the run, so the neighbour lists rebuild on both
  // sides of the checkpoint.
  for (std::size_t i = 0; i < p.size(); ++i)
    p.velocity[i] = 5.0 * V2(i % 2 ? 12.0 : -10.0, i % 3 ? 8.0 : -7.0);
  const double u_wall = 0.01 * units.lattice_speed();
  std::vector<flat_wall<2>> walls{flat_wall<2>::make(V2(0, 0), V2(0, 1)),
                                  flat_wall<2>::make(V2(0, H), V2(0, -1), V2(u_wall, 0))};
  const hertz<double> law({2e8, 0.29});
  dem_t::params dp;
  dp.allow_above_critical_time_step = true;
  dp.skin_fraction = 0.05;  // (the contact list follows the magnetic one: its skin is not used)
  const auto mp = magnetic_properties<2>::seed();
  return stepper_t(fluid_t(fp), units, dem_t(p, box, law, law, walls, central_difference{}, dp),
                   magnet_t({mp, 4.0, 0.0, on_failure::fall_back}, gauss_seidel{{1e-6, 100}}),
                   0.6 * units.time_step());
}

void require_identical(const stepper_t& a, const stepper_t& b) {
  REQUIRE(a.steps() == b.steps());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    REQUIRE(a.particles().position[i] == b.particles().position[i]);
    REQUIRE(a.particles().velocity[i] == b.particles().velocity[i]);
    REQUIRE(a.particles().omega[i] == b.particles().omega[i]);
    REQUIRE(a.particles().moment[i] == b.particles().moment[i]);
  }
  for (std::size_t y = 0; y < 30; ++y)
    for (std::size_t x = 0; x < 40; ++x) {
      const auto fa = a.fluid().at({x, y});
      const auto fb = b.fluid().at({x, y});
      REQUIRE(fa.rho == fb.rho);
      REQUIRE(fa.u == fb.u);
    }
}
}  // namespace

TEST_CASE("restart: a coupled run continues bit for bit from a checkpoint") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_restart.ckpt";
  stepper_t uninterrupted = make_scene();
  stepper_t first_half = make_scene();
  for (int k = 0; k < 40; ++k) uninterrupted.step(), first_half.step();
  first_half.save_checkpoint(path);
  const std::size_t rebuilds_at_checkpoint = uninterrupted.dem().neighbours().rebuilds();
  for (int k = 0; k < 40; ++k) uninterrupted.step();

  stepper_t restarted = make_scene();
  restarted.load_checkpoint(path);
  REQUIRE(restarted.steps() == 40);
  for (int k = 0; k < 40; ++k) restarted.step();
  require_identical(uninterrupted, restarted);
  // The continued run rebuilt its neighbour list after the checkpoint, from restored state.
  CHECK(uninterrupted.dem().neighbours().rebuilds() > rebuilds_at_checkpoint);
  CHECK(rebuilds_at_checkpoint > 1);
  fs::remove(path);
}

TEST_CASE("restart: a checkpoint of another kind of stepper is refused") {
  const fs::path path = fs::temp_directory_path() / "mrfluid_test_restart_kind.ckpt";
  stepper_t s = make_scene();
  s.step();
  s.save_checkpoint(path);
  coupled_stepper<D2Q9, bgk, no_particles, no_magnetism, no_integrator, no_hydrodynamics> plain{
      lattice_fluid<D2Q9, bgk, double>(fluid_params<2, double>{{40, 30}})};
  CHECK_THROWS_WITH_AS(plain.load_checkpoint(path), doctest::Contains("another kind of stepper"), io_error);
  fs::remove(path);
}
