// Exceptions thrown by mrfluid, and the helpers that build their messages.
//
// Every rejected input names the parameter and its value; every detected instability names the
// cause and where it happened (step, node or particle), so a user never gets garbage silently.
#pragma once

#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mrfluid {

/// Bad input: the message names the parameter, its value and the requirement it broke.
class invalid_parameter : public std::invalid_argument {
 public:
  invalid_parameter(std::string parameter, const std::string& message)
      : std::invalid_argument(message), parameter_(std::move(parameter)) {}
  [[nodiscard]] const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// A run became unstable (NaN, density out of range, energy blow-up, step above critical).
class instability_error : public std::runtime_error {
 public:
  instability_error(const std::string& message, std::size_t step)
      : std::runtime_error(message), step_(step) {}
  [[nodiscard]] std::size_t step() const noexcept { return step_; }

 private:
  std::size_t step_;
};

/// An iterative solver diverged or stalled; its result is never returned as an answer.
class solver_divergence : public std::runtime_error {
 public:
  solver_divergence(const std::string& message, int iterations, double residual)
      : std::runtime_error(message), iterations_(iterations), residual_(residual) {}
  [[nodiscard]] int iterations() const noexcept { return iterations_; }
  [[nodiscard]] double residual() const noexcept { return residual_; }

 private:
  int iterations_;
  double residual_;
};

/// Reading or writing a file failed (checkpoint, table, output).
class io_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
template <class T>
std::string to_text(const T& value) {
  std::ostringstream os;
  os.precision(10);
  os << value;
  return os.str();
}
}  // namespace detail

/// Throws invalid_parameter: "mrfluid: invalid <name> = <value>: <requirement>".
template <class T>
[[noreturn]] void throw_invalid(std::string_view name, const T& value, std::string_view requirement) {
  throw invalid_parameter(std::string(name), "mrfluid: invalid " + std::string(name) + " = " +
                                                 detail::to_text(value) + ": " + std::string(requirement));
}

/// Checks one input; on failure throws invalid_parameter naming it.
template <class T>
void require(bool ok, std::string_view name, const T& value, std::string_view requirement) {
  if (!ok) throw_invalid(name, value, requirement);
}

}  // namespace mrfluid
