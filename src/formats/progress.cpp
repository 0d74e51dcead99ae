#include "formats/progress.hpp"

#include <cmath>
#include <fmt/format.h>
#include <unistd.h>

namespace winnow {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = long(std::lround(seconds));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

std::string format_step_rate(double rate) {
  if (!std::isfinite(rate) || rate <= 0.0) return "-- steps/s";
  if (rate >= 10.0) return fmt::format("{:.0f} steps/s", rate);
  if (rate >= 1.0) return fmt::format("{:.1f} steps/s", rate);
  return fmt::format("{:.3g} s/step", 1.0 / rate);
}

Progress::Progress(double end_time, double interval_seconds, std::FILE* out, double start_time, long start_steps)
    : end_time_(end_time), start_time_(start_time), interval_(interval_seconds), out_(out),
      tty_(isatty(fileno(out)) != 0), start_(clock::now()), last_(start_), start_steps_(start_steps),
      last_steps_(start_steps) {}

double Progress::elapsed() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

bool Progress::due() const { return std::chrono::duration<double>(clock::now() - last_).count() >= interval_; }

std::string Progress::line(double sim_time, long steps, const std::string& extra) const {
  const double wall = elapsed();
  const double frac = end_time_ > 0 ? sim_time / end_time_ : 1.0;
  const double span = end_time_ - start_time_;  // what this run has to cover
  const double run_frac = span > 0 ? (sim_time - start_time_) / span : 1.0;
  const double eta = run_frac > 0 ? wall * (1.0 - run_frac) / run_frac : NAN;
  return fmt::format("t = {:.4g} / {:.4g} s ({:5.1f}%) | step {} | {} | elapsed {} | ETA {}{}", sim_time,
                     end_time_, 100.0 * frac, steps, format_step_rate(rate_), format_duration(wall), format_duration(eta),
                     extra.empty() ? "" : " | " + extra);
}

void Progress::update(double sim_time, long steps, const std::string& extra, bool force) {
  const auto now = clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (!force && since < interval_) return;
  if (since > 0) rate_ = double(steps - last_steps_) / since;
  last_ = now;
  last_steps_ = steps;
  const std::string l = line(sim_time, steps, extra);
  if (tty_)
    std::fprintf(out_, "\r\033[K%s", l.c_str());
  else
    std::fprintf(out_, "%s\n", l.c_str());
  std::fflush(out_);
}

void Progress::finish(double sim_time, long steps, const std::string& extra) {
  const double wall = elapsed();
  rate_ = wall > 0 ? double(steps - start_steps_) / wall : 0.0;
  const std::string l = line(sim_time, steps, extra);
  std::fprintf(out_, tty_ ? "\r\033[K%s\n" : "%s\n", l.c_str());
  std::fflush(out_);
}

}  // namespace winnow
