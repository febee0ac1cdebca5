// Must not compile: a D2Q9-shaped lattice whose diagonal weight is 1/35 instead of 1/36.
#include <mrfluid/lattice/D2Q9.hpp>
#include <mrfluid/lbm/fluid.hpp>

struct bad_d2q9 {
  static constexpr int d = 2;
  static constexpr int q = 9;
  static constexpr auto c = mrfluid::D2Q9::c;
  static constexpr auto opposite = mrfluid::D2Q9::opposite;
  template <class T>
  static constexpr std::array<T, 9> w{T(4) / T(9),  T(1) / T(9),  T(1) / T(9),  T(1) / T(9), T(1) / T(9),
                                      T(1) / T(35), T(1) / T(36), T(1) / T(36), T(1) / T(36)};
  template <class T>
  static constexpr T cs2 = T(1) / T(3);
};

int main() {
  mrfluid::lattice_fluid<bad_d2q9>::params p;
  return int(p.extent[0]);
}
