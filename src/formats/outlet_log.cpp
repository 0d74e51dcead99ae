#include "formats/outlet_log.hpp"

#include "formats/csv_rows.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <stdexcept>

namespace winnow {

OutletLog::OutletLog(const std::string& path, const std::vector<std::string>& names, const OutletTotals& start,
                     double time)
    : last_(start), last_time_(time) {
  const bool append = time > 0.0 && std::filesystem::exists(path);
  if (append) drop_csv_rows_after(path, time);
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
