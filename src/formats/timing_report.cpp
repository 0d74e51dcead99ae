#include "formats/timing_report.hpp"

#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "formats/atomic_file.hpp"

namespace winnow {

TimingReport::TimingReport(const std::string& csv_path, std::vector<std::string> parts,
                           std::vector<std::string> marks)
    : parts_(std::move(parts)), marks_(std::move(marks)), sums_(parts_.size() + 1, 0.0), csv_path_(csv_path) {
  csv_ = std::fopen(csv_path.c_str(), "w");
  if (!csv_) throw std::runtime_error(fmt::format("cannot write the timing report {}", csv_path));
  std::fprintf(csv_, "step,total");
  for (const std::string& p : parts_) std::fprintf(csv_, ",%s", p.c_str());
  std::fprintf(csv_, ",other");
  for (const std::string& m : marks_) std::fprintf(csv_, ",at.%s", m.c_str());
  std::fprintf(csv_, "\n");
}

TimingReport::~TimingReport() {
  if (csv_) std::fclose(csv_);
}

void TimingReport::row(long step, double total, const std::vector<double>& parts, const std::vector<double>& marks) {
  if (parts.size() != parts_.size() || marks.size() != marks_.size())
    throw std::logic_error(fmt::format("a timing row of {} parts and {} marks for a report of {} and {}", parts.size(),
                                       marks.size(), parts_.size(), marks_.size()));
  double covered = 0.0;
  std::fprintf(csv_, "%ld,%.9g", step, total);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    std::fprintf(csv_, ",%.9g", parts[k]);
    sums_[k] += parts[k];
    covered += parts[k];
  }
  std::fprintf(csv_, ",%.9g", total - covered);
  for (double m : marks) std::fprintf(csv_, ",%.17g", m);
  std::fprintf(csv_, "\n");
  sums_.back() += total - covered;
  total_ += total;
  ++rows_;
}

void TimingReport::write_summary(const std::string& json_path, const std::map<std::string, double>& facts) const {
  std::fflush(csv_);
  const double steps = rows_ > 0 ? double(rows_) : 1.0;
  std::string j = fmt::format("{{\n  \"steps\": {},\n  \"mean_step_seconds\": {:.9g},\n", rows_, total_ / steps);
  for (const auto& [key, value] : facts) j += fmt::format("  \"{}\": {:.9g},\n", key, value);
  j += "  \"parts\": {\n";
  for (std::size_t k = 0; k < sums_.size(); ++k) {
    const std::string& name = k < parts_.size() ? parts_[k] : std::string("other");
    j += fmt::format("    \"{}\": {{\"mean_seconds\": {:.9g}, \"share\": {:.6g}}}{}\n", name, sums_[k] / steps,
                     total_ > 0.0 ? sums_[k] / total_ : 0.0, k + 1 < sums_.size() ? "," : "");
  }
  j += fmt::format("  }},\n  \"csv\": \"{}\"\n}}\n", csv_path_);
  write_file_atomically(json_path, j, Durability::buffered);
}

std::map<long, std::map<std::string, double>> read_timing_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read the timing report {}", path));
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream h(line); std::getline(h, cell, ',');) names.push_back(cell);
  if (names.size() < 2 || names[0] != "step")
    throw std::runtime_error(fmt::format("{} is not a timing report (its header is \"{}\")", path, line));
  std::map<long, std::map<std::string, double>> rows;
  for (long number = 2; std::getline(in, line); ++number) {
    std::istringstream r(line);
    std::vector<double> v;
    for (; std::getline(r, cell, ',');) v.push_back(std::stod(cell));
    if (v.size() != names.size())
      throw std::runtime_error(fmt::format("{}:{}: {} values for {} columns", path, number, v.size(), names.size()));
    auto& row = rows[long(v[0])];
    for (std::size_t k = 1; k < names.size(); ++k) row[names[k]] = v[k];
  }
  return rows;
}

}  // namespace winnow
