#pragma once
// outlets.csv: per outlet, the particles and mass taken in each interval and
// in total. One row per [output] outlet_interval of simulated time.
#include <cstdio>
#include <string>
#include <vector>

#include "dem/outlets.hpp"

namespace winnow {

class OutletLog {
 public:
  // A restarted run (time > 0) appends to the file the first run wrote,
  // after dropping its rows later than `time`. A row for a time that is not
  // later than the last row's is skipped (no interval has passed).
  OutletLog(const std::string& path, const std::vector<std::string>& names, const OutletTotals& start, double time);
  ~OutletLog();
  OutletLog(const OutletLog&) = delete;
  OutletLog& operator=(const OutletLog&) = delete;
  void row(double time, const OutletTotals& totals);

 private:
  std::FILE* file_ = nullptr;
  OutletTotals last_;
  double last_time_ = 0.0;
};

}  // namespace winnow
