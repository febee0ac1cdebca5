// What palabos_d2q9.cpp and palabos_d3q19.cpp share: the argument parsing and the run itself (the
// collision-free first step of the time convention, the warm-up, the timed steps). Included after
// the Palabos headers of the program's dimension.
#pragma once

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace palabos_run {

/// A non-negative integer argument, or an error naming it and its value.
inline long parse_count(const char* name, const char* text, long min) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < min)
    throw std::invalid_argument(std::string(name) + " = '" + text +
                                "': must be an integer >= " + std::to_string(min));
  return v;
}

/// Periodic, statistics off, initialised at equilibrium by `init`; one step with the lattice's
/// omega = 0 dynamics (the identity: the equilibrium streamed once, untimed), then omega, WARMUP
/// steps, and STEPS timed steps of collideAndStream(). Returns the timed seconds.
template <class Lattice, class Init>
double run(Lattice& lattice, const Init& init, double omega, long warmup, long steps) {
  lattice.periodicity().toggleAll(true);
  lattice.toggleInternalStatistics(false);
  plb::initializeAtEquilibrium(lattice, lattice.getBoundingBox(), init);
  lattice.initialize();
  lattice.collideAndStream();  // omega = 0: streams the equilibrium once (the time convention)
  plb::setOmega(lattice, lattice.getBoundingBox(), omega);
  for (long s = 0; s < warmup; ++s) lattice.collideAndStream();
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) lattice.collideAndStream();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace palabos_run
