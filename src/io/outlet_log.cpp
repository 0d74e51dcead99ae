#include "io/outlet_log.hpp"

#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <stdexcept>

namespace winnow {

namespace {

// A restart continues at `time`: rows the first run wrote after it (it ran
// on past its last checkpoint) are dropped, so no interval is counted twice.
void drop_rows_after(const std::string& path, double time) {
  std::ifstream in(path);
  std::string line, kept;
  for (bool header = true; std::getline(in, line); header = false) {
    if (!header && !(std::strtod(line.c_str(), nullptr) <= time * (1.0 + 1e-12))) break;
    kept += line + '\n';
  }
  in.close();
  write_file_atomically(path, kept, Durability::buffered);
}

}  // namespace

OutletLog::OutletLog(const std::string& path, const std::vector<std::string>& names, const OutletTotals& start,
                     double time)
    : last_(start), last_time_(time) {
  const bool append = time > 0.0 && std::filesystem::exists(path);
  if (append) drop_rows_after(path, time);
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!file_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  if (append) return;
  std::string header = "time_s";
  for (const std::string& n : names)
    header += fmt::format(",{0}_count,{0}_mass_kg,{0}_total_count,{0}_total_mass_kg", n);
  std::fprintf(file_, "%s\n", header.c_str());
  std::fflush(file_);
}

OutletLog::~OutletLog() {
  if (file_) std::fclose(file_);
}

void OutletLog::row(double time, const OutletTotals& totals) {
  if (time <= last_time_ && last_time_ > 0.0) return;  // this interval has its row (a restart's first, a final one)
  last_time_ = time;
  std::string line = fmt::format("{:.9g}", time);
  for (std::size_t k = 0; k < totals.count.size(); ++k)
    line += fmt::format(",{},{:.9g},{},{:.9g}", totals.count[k] - last_.count[k], totals.mass[k] - last_.mass[k],
                        totals.count[k], totals.mass[k]);
  std::fprintf(file_, "%s\n", line.c_str());
  std::fflush(file_);
  last_ = totals;
}

}  // namespace winnow
