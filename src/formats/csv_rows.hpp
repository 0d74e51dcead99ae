#pragma once
// Logs that a restart continues (outlets.csv, monitors.csv): rows whose
// first column is the simulated time.
#include <string>

namespace winnow {

// A restart continues at `time`: rows the first run wrote after it (it ran
// on past its last checkpoint) are dropped, so no interval is counted
// twice. The header (the first line) stays.
void drop_csv_rows_after(const std::string& path, double time);

}  // namespace winnow
