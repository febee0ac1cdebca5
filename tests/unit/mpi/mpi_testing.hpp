// What the MPI tests share: the world's size and this rank, and a writer that captures
// lattice_fluid::save's double sections (the serial populations to compare with).
#pragma once

#include <mpi.h>

#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace mrfluid::testing {

inline int world_size() {
  int n = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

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
