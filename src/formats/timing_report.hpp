#pragma once
// Per-step timing reports of a coupled run (docs/performance.md, "Timing
// reports"): a CSV with one row per CFD step of named, measured intervals
// (seconds) that together with "other" (the step's time no part covers)
// add up to the step, and a JSON file of their means and shares. A row may
// also carry marks ("at.NAME"): instants on the machine's monotonic clock,
// which both sides of a link on one host share, so that their reports can
// be laid side by side; marks are not parts.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace winnow {

class TimingReport {
 public:
  // Writes the CSV header now; `parts` name the intervals of each row,
  // `marks` its instants (written as "at.NAME").
  TimingReport(const std::string& csv_path, std::vector<std::string> parts, std::vector<std::string> marks = {});
  ~TimingReport();
  TimingReport(const TimingReport&) = delete;
  TimingReport& operator=(const TimingReport&) = delete;

  // One CFD step: its wall time and each part's seconds, in the order of
  // the names; "other" = total minus their sum.
  void row(long step, double total, const std::vector<double>& parts, const std::vector<double>& marks = {});
  long rows() const { return rows_; }
  // The JSON summary: means per step and shares of the mean step, with
  // `facts` (particle count, cells, ...) beside them.
  void write_summary(const std::string& json_path, const std::map<std::string, double>& facts) const;

 private:
  std::vector<std::string> parts_, marks_;
  std::vector<double> sums_;  // parts, then other
  double total_ = 0.0;
  long rows_ = 0;
  std::FILE* csv_ = nullptr;
  std::string csv_path_;
};

// The rows of a timing CSV (as TimingReport writes it), keyed by step:
// column name -> seconds ("total", the parts, "other", the "at." marks). Throws std::runtime_error if it cannot be read.
std::map<long, std::map<std::string, double>> read_timing_csv(const std::string& path);

}  // namespace winnow
