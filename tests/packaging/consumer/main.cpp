// Downstream use: include the umbrella header and instantiate library types.
#include <cstdio>
#include <mrfluid/mrfluid.hpp>

int main() {
  const mrfluid::periodic_box<2> box({0.0, 0.0}, {1.0, 1.0}, {true, true});
  std::printf("mrfluid %s consumer: box area %.3f\n", mrfluid::version_string, box.volume());
  return box.volume() == 1.0 ? 0 : 1;
}
