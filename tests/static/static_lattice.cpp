// Compile-time checks of the lattice descriptors and the Lattice concept (mp-units style).
#include <doctest/doctest.h>

#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lattice/D3Q19.hpp>

namespace {
using mrfluid::exact_rational;
namespace inv = mrfluid::lattice_invariants;

static_assert(mrfluid::Lattice<mrfluid::D2Q9>);
static_assert(mrfluid::Lattice<mrfluid::D3Q19>);
static_assert(!mrfluid::Lattice<int>);
static_assert(!std::is_default_constructible_v<mrfluid::D2Q9>, "descriptors are never instantiated");
static_assert(inv::hold<mrfluid::D2Q9>());
static_assert(inv::hold<mrfluid::D3Q19>());

// Exact weights: 1/36 in double is the correctly rounded quotient, not a truncated decimal.
static_assert(mrfluid::D2Q9::w<double>[5] == 1.0 / 36.0);
static_assert(mrfluid::D3Q19::w<float>[1] == 1.0f / 18.0f);
static_assert(mrfluid::D2Q9::w<exact_rational>[0] == exact_rational(4, 9));

// A wrong weight is caught exactly: move 1/36 from one diagonal to the rest weight (sum stays 1).
constexpr auto wrong_weights = [] {
  auto w = mrfluid::D2Q9::w<exact_rational>;
  w[5] = exact_rational(0);
  w[0] = w[0] + exact_rational(1, 36);
  return w;
}();
static_assert(inv::weights_sum_to_one(wrong_weights) == false);  // a zero weight is not positive
static_assert(!inv::odd_moments_vanish(mrfluid::D2Q9::c, wrong_weights));
static_assert(!inv::second_moment_isotropic(mrfluid::D2Q9::c, wrong_weights, exact_rational(1, 3)));

// A non-lattice type: missing weights.
struct no_weights {
  static constexpr int d = 2;
  static constexpr int q = 9;
  static constexpr std::array<std::array<int, 2>, 9> c{};
  static constexpr std::array<int, 9> opposite{};
};
static_assert(!mrfluid::Lattice<no_weights>);
}  // namespace

TEST_CASE("static lattice checks compiled") { CHECK(true); }
