#include "formats/wall_load_log.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

#include "formats/csv_rows.hpp"

namespace winnow {

WallLoadLog::WallLoadLog(const std::string& path, Vec3 start, double time) : last_impulse_(start), last_time_(time) {
  const bool append = time > 0.0 && std::filesystem::exists(path);
  if (append) drop_csv_rows_after(path, time);
  file_ = std::fopen(path.c_str(), append ? "a" : "w");
  if (!file_) throw std::runtime_error(fmt::format("cannot write {}: {}", path, std::strerror(errno)));
  if (append) return;
  std::fprintf(file_, "time_s,mean_force_x_N,mean_force_y_N,mean_force_z_N\n");
  std::fflush(file_);
}

WallLoadLog::~WallLoadLog() {
  if (file_) std::fclose(file_);
}

void WallLoadLog::row(double time, Vec3 impulse) {
  if (!(time > last_time_)) return;  // this interval has its row (a final one at an interval's end)
  const Vec3 f = (1.0 / (time - last_time_)) * (impulse - last_impulse_);
  std::fprintf(file_, "%s\n", fmt::format("{:.9g},{:.9g},{:.9g},{:.9g}", time, f.x, f.y, f.z).c_str());
  std::fflush(file_);
  last_time_ = time;
  last_impulse_ = impulse;
}

}  // namespace winnow
