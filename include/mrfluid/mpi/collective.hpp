// What every MPI part of mrfluid shares: the MPI type of a Real, a checked MPI call, and the
// agreement on errors that keeps a collective call collective when one rank fails (every rank
// throws the same type, so a catch works the same on all of them).
#pragma once

#include <mpi.h>

#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "mrfluid/core/errors.hpp"

namespace mrfluid::detail {

template <class Real>
MPI_Datatype mpi_real() noexcept {
  static_assert(std::is_same_v<Real, double> || std::is_same_v<Real, float>, "mrfluid::mpi: double or float");
  return std::is_same_v<Real, double> ? MPI_DOUBLE : MPI_FLOAT;
}

/// An MPI call that failed: invalid_parameter is not the right error, a runtime_error names it.
inline void mpi_check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("mrfluid: MPI call failed: ") + what);
}

/// Collective over `comm`: every rank learns whether any failed. The first rank that failed
/// rethrows its error; every other rank throws the same type (invalid_parameter, io_error, or
/// runtime_error) with that rank's message, prefixed with its number. `who` names the component.
inline void agree_or_throw(MPI_Comm comm, const std::exception_ptr& error, const char* who,
                           const char* what) {
  int rank = 0;
  mpi_check(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  const int mine = error ? rank : std::numeric_limits<int>::max();
  int first = 0;
  mpi_check(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm), "MPI_Allreduce (agreement)");
  if (first == std::numeric_limits<int>::max()) return;
  int kind = 0;  // 1 invalid_parameter, 2 io_error, 0 anything else
  std::string message, parameter;
  if (rank == first) {
    try {
      std::rethrow_exception(error);
    } catch (const invalid_parameter& e) {
      kind = 1, message = e.what(), parameter = e.parameter();
    } catch (const io_error& e) {
      kind = 2, message = e.what();
    } catch (const std::exception& e) {
      message = e.what();
    } catch (...) {
      message = "an unknown exception";
    }
  }
  mpi_check(MPI_Bcast(&kind, 1, MPI_INT, first, comm), "MPI_Bcast (agreement)");
  const auto share = [&](std::string& text) {
    int length = int(text.size());
    mpi_check(MPI_Bcast(&length, 1, MPI_INT, first, comm), "MPI_Bcast (agreement)");
    text.resize(std::size_t(length));
    mpi_check(MPI_Bcast(text.data(), length, MPI_CHAR, first, comm), "MPI_Bcast (agreement)");
  };
  share(message);
  share(parameter);
  if (rank == first) std::rethrow_exception(error);
  const std::string text = std::string("mrfluid: ") + who + ": " + what + " failed on rank " +
                           std::to_string(first) + ": " + message;
  if (kind == 1) throw invalid_parameter(parameter, text);
  if (kind == 2) throw io_error(text);
  throw std::runtime_error(text);
}

}  // namespace mrfluid::detail

namespace mrfluid {

/// This process's rank in `comm` (MPI_Comm_rank, checked).
[[nodiscard]] inline int rank_in(MPI_Comm comm) {
  int r = 0;
  detail::mpi_check(MPI_Comm_rank(comm, &r), "MPI_Comm_rank");
  return r;
}
/// The number of ranks of `comm` (MPI_Comm_size, checked).
[[nodiscard]] inline int size_of(MPI_Comm comm) {
  int n = 0;
  detail::mpi_check(MPI_Comm_size(comm, &n), "MPI_Comm_size");
  return n;
}

}  // namespace mrfluid
