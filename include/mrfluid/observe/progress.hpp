// Progress of a long run: one line every few seconds of wall time with the step, the physical
// time, the fraction done, steps per second, the time to go and the run's key observable.
//
//   progress_meter progress("strain", o.strain);                  // the measure of "done" and its end
//   while (...) { s.step(); progress.update(s.steps(), s.time(), strain, "stress 48.3 Pa"); }
//
//   progress_observer<> hook{100, progress_meter("", t_end)};   // coupled_stepper::run's hook (t_end [s])
//   sys.run(steps, hook);
//
// Lines, never carriage returns, so a log file reads like the terminal; every 2 s on a terminal
// and every 10 s otherwise (progress_params::every_seconds overrides both). The clock is read once per
// update; a step costs far more.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace mrfluid {

struct progress_params {
  double every_seconds = 0;  ///< 0: 2 s on a terminal, 10 s otherwise
  std::FILE* stream = stdout;
};

class progress_meter {
 public:
  using params = progress_params;

  /// measure: what `done` counts (e.g. "strain"; empty: the physical time [s]); end: its value at
  /// the end of the run.
  progress_meter(std::string measure, double end, params p = {})
      : measure_(std::move(measure)), end_(end), stream_(p.stream), every_(p.every_seconds) {
    if (every_ <= 0) every_ = isatty(fileno(stream_)) ? 2.0 : 10.0;
    start_ = last_ = clock::now();
  }

  /// True when a line is due (every_seconds have passed since the last one).
  [[nodiscard]] bool due() const { return seconds(clock::now() - last_) >= every_; }

  /// Prints a line when one is due; true when it printed.
  bool update(std::size_t steps, double time, double done, std::string_view observable = {}) {
    const auto now = clock::now();
    if (seconds(now - last_) < every_) return false;
    last_ = now;
    const double wall = seconds(now - start_);
    const double rate = static_cast<double>(steps - first_steps_) / wall;
    const double fraction = end_ > 0 ? done / end_ : 0.0;
    const double to_go = fraction > 0 ? wall * (1 - fraction) / fraction : 0.0;
    char where[160];
    if (measure_.empty())  // done is the physical time
      std::snprintf(where, sizeof where, "t = %.4g of %.4g s (%.1f %%)", time, end_, 100 * fraction);
    else
      std::snprintf(where, sizeof where, "t = %.4g s, %s %.4g of %.4g (%.1f %%)", time, measure_.c_str(),
                    done, end_, 100 * fraction);
    std::fprintf(stream_, "  step %zu, %s, %.0f steps/s, ETA %s%s%.*s\n", steps, where, rate,
                 duration(to_go).c_str(), observable.empty() ? "" : "; ", static_cast<int>(observable.size()),
                 observable.data());
    std::fflush(stream_);
    return true;
  }

  /// Restarts the rate's clock at `steps` (e.g. after a warm-up that should not count).
  void restart(std::size_t steps) {
    first_steps_ = steps;
    start_ = last_ = clock::now();
  }

  /// Wall seconds since the start (or the last restart).
  [[nodiscard]] double elapsed() const { return seconds(clock::now() - start_); }

  /// "42 s", "12 min 5 s", "3 h 20 min".
  [[nodiscard]] static std::string duration(double s) {
    char b[48];
    if (s < 60)
      std::snprintf(b, sizeof b, "%.0f s", s);
    else if (s < 3600)
      std::snprintf(b, sizeof b, "%d min %d s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
    else
      std::snprintf(b, sizeof b, "%d h %d min", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
    return b;
  }

 private:
  using clock = std::chrono::steady_clock;
  static double seconds(clock::duration d) { return std::chrono::duration<double>(d).count(); }
  std::string measure_;
  double end_;
  std::FILE* stream_;
  double every_;
  std::size_t first_steps_ = 0;
  clock::time_point start_, last_;
};

/// No observable on the progress line.
struct no_observable {
  template <class Stepper>
  std::string operator()(const Stepper&) const {
    return {};
  }
};

/// coupled_stepper::run's progress hook: `done` is the physical time (give the meter an empty
/// measure and the end time [s]);
/// observable(stepper) returns the text shown after the time to go.
template <class Observable = no_observable>
struct progress_observer {
  std::size_t interval = 100;
  progress_meter meter;
  Observable observable{};
  template <class Stepper>
  void operator()(const Stepper& s) {
    if (meter.due()) meter.update(s.steps(), s.time(), s.time(), observable(s));
  }
};

}  // namespace mrfluid
