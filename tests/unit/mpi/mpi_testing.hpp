// What the MPI tests share: the world's size and this rank (mpi/collective.hpp's), and a writer that captures
// lattice_fluid::save's double sections (the serial populations to compare with).
#pragma once

#include <mpi.h>

#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "mrfluid/mpi/collective.hpp"

namespace mrfluid::testing {

inline int world_size() { return size_of(MPI_COMM_WORLD); }
inline int world_rank() { return rank_in(MPI_COMM_WORLD); }

/// Captures lattice_fluid::save's sections (only what the comparisons need: the doubles).
struct capture {
  std::map<std::string, std::vector<double>> doubles;
  template <class T>
  void add(const std::string& name, const std::vector<T>& v) {
    if constexpr (std::is_same_v<T, double>) doubles[name] = v;
  }
  template <class T>
  void add_scalar(const std::string&, T) {}
};

}  // namespace mrfluid::testing
