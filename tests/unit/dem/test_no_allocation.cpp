// dem_system::step allocates nothing once the neighbour list has reached its capacity: the
// global operator new of this test program counts allocations during the measured steps; with
// a frictional law too (the contact springs' records reach their working size and stay).
#include <doctest/doctest.h>

// g++ 12 flags the free() in the replaced operator delete as mismatched with operator new (it
// cannot see that operator new is replaced by malloc here).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <mrfluid/dem/contact/frictional.hpp>
#include <mrfluid/dem/contact/hertz.hpp>
#include <mrfluid/dem/dem_system.hpp>
#include <mrfluid/dem/respa.hpp>
#include <mrfluid/integrate/velocity_verlet.hpp>

namespace {
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {
// 400 spheres with random velocities between a fixed floor and a moving lid (periodic along x):
// 3000 warm-up steps (the lists and histories grow to their working size), then 3000 steps during
// which no operator new may run, while the neighbour list is rebuilt.
template <class Law, class Integ>
void check_no_allocation(const Law& law, Integ integ, double step_factor, unsigned seed) {
  using v2 = Eigen::Vector2d;
  mrfluid::particle_set<2> p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int a = 0; a < 20; ++a)
    for (int b = 0; b < 20; ++b)
      p.add_with_mass(v2(2.5 * a + 1.5, 2.5 * b + 1.5), 1.0, 1.0, v2(u(rng), u(rng)));
  const mrfluid::periodic_box<2> box(v2(0, 0), v2(50, 50), {true, false});
  std::vector<mrfluid::flat_wall<2>> walls{mrfluid::flat_wall<2>::make(v2(0, 0), v2(0, 1)),
                                           mrfluid::flat_wall<2>::make(v2(0, 50), v2(0, -1), v2(1, 0))};
  mrfluid::dem_system<2, Law, Integ> sys(p, box, law, law, walls, integ);
  const double dt = step_factor * sys.recommended_time_step();
  for (int s = 0; s < 3000; ++s) sys.step(dt);
  const std::size_t rebuilds = sys.neighbours().rebuilds();
  const long before = allocations.load();
  for (int s = 0; s < 3000; ++s) sys.step(dt);
  const long during = allocations.load() - before;
  MESSAGE("rebuilds during the measured steps: " << sys.neighbours().rebuilds() - rebuilds);
  CHECK(sys.neighbours().rebuilds() > rebuilds);  // rebuilds happened and did not allocate
  if constexpr (mrfluid::FrictionalContactLaw<Law>) CHECK(sys.contact_springs().slip_work() > 0);
  CHECK(during == 0);
}
}  // namespace

TEST_CASE("dem_system: no allocation inside step() after warm-up, with and without collision sub-stepping") {
  const mrfluid::hertz<> law({.youngs_modulus = 1e5, .poisson_ratio = 0.3});
  check_no_allocation(law, mrfluid::velocity_verlet{}, 1.0, 4);
  check_no_allocation(law, mrfluid::respa<mrfluid::velocity_verlet>(8), 1.0, 4);
}

TEST_CASE(
    "dem_system with friction: no allocation inside step() after warm-up, with and without sub-stepping") {
  using law_t = mrfluid::frictional<mrfluid::hertz<>, mrfluid::mindlin_tangential<>,
                                    mrfluid::elastic_plastic_rolling<>>;
  const law_t law({{1e5, 0.3}, {1e5, 0.3, 0.5}, {0.1}});
  check_no_allocation(law, mrfluid::velocity_verlet{}, 1.0, 5);
  check_no_allocation(law, mrfluid::respa<mrfluid::velocity_verlet>(8), 8.0, 5);
}
