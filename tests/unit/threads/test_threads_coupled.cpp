// The coupled resolved scene on threads: a planned shear cell with mutual dipoles (the seed's
// scheme: coverage map, PSM sweep, load sums, DEM sub-steps, Gauss-Seidel) gives the same state bit
// for bit with 1, 2 and 3 threads, and a checkpoint written with one thread count continues bit
// for bit with another.
#include <doctest/doctest.h>

#include <random>

#include <mrfluid/coupling/solid_fraction.hpp>
#include <mrfluid/magnetic/mutual_dipole.hpp>
#include <mrfluid/plan/planned_components.hpp>
#include <mrfluid/plan/planned_magnet.hpp>
#include <mrfluid/plan/planned_stepper.hpp>

#include "thread_runs.hpp"

using namespace mrfluid;

namespace {

// A 160 h x 80 h shear cell at 750 1/s with 60 spheres (R = 3 h, 13 % area): three lattice chunks
// of >= 4096 nodes and several coverage and load chunks, so that every thread has work.
scene_plan sheared_cell(magnetic_choice magnetic) {
  physical_scene sc;
  sc.box = {160 * sc.lattice_spacing, 80 * sc.lattice_spacing, 0};
  sc.particles = 60;
  sc.shear_rate = 750;
  sc.duration = 0.1;
  sc.duration_in = duration_unit::strain;
  plan_choices c;
  c.hydrodynamics = hydrodynamics_choice::resolved;
  c.magnetic = magnetic;
  return plan_scene(sc, plan_bounds{}, c);
}

template <class F>
void with_sheared_cell(const scene_plan& plan, F&& f) {
  with_planned_collision(plan, [&]<class Psm>(std::type_identity<Psm>) {
    planned_magnet_options m;
    with_planned_magnet<2>(plan, m, [&](auto magnet) {
      f([&] { return make_planned_stepper<Psm>(plan, random_planned_particles<2>(plan, 7), magnet); });
    });
  });
}

}  // namespace

TEST_CASE("threads: the planned shear cell with mutual dipoles is bit for bit the same for 1-3 threads") {
  const auto plan = sheared_cell(magnetic_choice::mutual);
  with_sheared_cell(plan, [&](auto make) {
    std::string serial;
    for (int t : thread_runs::counts()) {
      CAPTURE(t);
      const thread_count_scope scope(t);
      auto s = make();
      for (int k = 0; k < 9; ++k) s.step();
      const std::string bytes = thread_runs::checkpoint_bytes(s, "coupled");
      if (t == 1) {
        serial = bytes;
        // not a trivial pass: the fluid has moved the particles
        CHECK(s.particles().velocity[0].norm() > 0);
      } else {
        CHECK(bytes == serial);
      }
    }
  });
}

TEST_CASE("threads: a checkpoint written with 2 threads continues bit for bit with 1 and 3") {
  if (!threads_enabled) return;
  const auto plan = sheared_cell(magnetic_choice::mutual);
  with_sheared_cell(plan, [&](auto make) {
    const auto path = thread_runs::scratch("restart");
    std::string uninterrupted;
    {
      const thread_count_scope scope(1);
      auto s = make();
      for (int k = 0; k < 10; ++k) s.step();
      uninterrupted = thread_runs::checkpoint_bytes(s, "uninterrupted");
    }
    {
      const thread_count_scope scope(2);
      auto s = make();
      for (int k = 0; k < 5; ++k) s.step();
      s.save_checkpoint(path);
    }
    for (int t : {1, 3}) {
      CAPTURE(t);
      const thread_count_scope scope(t);
      auto s = make();
      s.load_checkpoint(path);
      for (int k = 0; k < 5; ++k) s.step();
      CHECK(thread_runs::checkpoint_bytes(s, "continued") == uninterrupted);
    }
    std::filesystem::remove(path);
  });
}

TEST_CASE("threads: a coverage map of 6000 discs (binning, bands, entries) is the same for 1-3 threads") {
  // 6000 discs of radius 1.6 at random on a periodic 401 x 300 lattice (some overlapping): the
  // binning runs in 3 chunks of particles, the bands on every thread; 401 nodes a row put the
  // band boundaries (40 rows) off a multiple of 64 nodes, where a by-node bit word would span two
  // bands mapped on two threads
  const lattice_extent<2> lat{{401, 300}, {true, true}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 401.0), uy(0.0, 300.0), uv(-0.01, 0.01);
  std::vector<Eigen::Vector2d> x, v;
  std::vector<double> r, w;
  for (int k = 0; k < 6000; ++k) {
    x.emplace_back(ux(rng), uy(rng)), v.emplace_back(uv(rng), uv(rng));
    r.push_back(1.6), w.push_back(uv(rng));
  }
  const auto map_bytes = [&](int threads) {
    const thread_count_scope scope(threads);
    solid_coverage<2> cov(lat);
    cov.build(x, r, v, w);
    std::string bytes;
    for (const auto& e : cov.entries()) {
      bytes.append(reinterpret_cast<const char*>(&e.node), sizeof(e.node));
      bytes.append(reinterpret_cast<const char*>(&e.particle), sizeof(e.particle));
      bytes.append(reinterpret_cast<const char*>(&e.gamma), sizeof(e.gamma));
      bytes.append(reinterpret_cast<const char*>(e.velocity.data()), sizeof(double) * 2);
    }
    for (std::size_t node = 0; node < lat.nodes(); node += 7) {
      const auto h = cov.head(node);
      bytes.append(reinterpret_cast<const char*>(&h), sizeof(h));
    }
    CHECK(cov.entries().size() > 40000);  // every disc covers ~8 cells
    return bytes;
  };
  thread_runs::same_for_every_thread_count(map_bytes);
}
