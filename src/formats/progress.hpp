#pragma once
// One progress line for long runs: simulated time, steps per second, ETA.
// On a terminal the line is redrawn in place; in a log a new line is printed
// at each interval.
#include <chrono>
#include <cstdio>
#include <string>

namespace winnow {

class Progress {
 public:
  // `start_time`, `start_steps`: where this run began (a restart's time and
  // step count), so that the ETA and the rate are this run's own.
  Progress(double end_time, double interval_seconds, std::FILE* out, double start_time = 0.0, long start_steps = 0);
  // Prints if the interval has passed since the last line (or `force`).
  void update(double sim_time, long steps, const std::string& extra, bool force = false);
  void finish(double sim_time, long steps, const std::string& extra);
  double elapsed() const;
  // True once the interval has passed since the last printed line.
  bool due() const;

 private:
  std::string line(double sim_time, long steps, const std::string& extra) const;

  using clock = std::chrono::steady_clock;
  double end_time_, start_time_;
  double interval_;
  std::FILE* out_;
  bool tty_;
  clock::time_point start_, last_;
  long start_steps_, last_steps_;
  double rate_ = 0.0;
};

// "1:02:03" / "2:03"
std::string format_duration(double seconds);
// A step rate as a person reads it: "120 steps/s", "2.5 steps/s", or, for
// steps slower than a second (a million-sphere bed), "3.42 s/step".
std::string format_step_rate(double steps_per_second);

}  // namespace winnow
