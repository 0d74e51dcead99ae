#pragma once
// Tables for the validation report (scripts/validate writes
// docs/validation/ from them). A test that measures a validation quantity
// records what it measured beside what it compared it with; the table is
// written as CSV to $WINNOW_VALIDATION_OUT/<name>.csv when that variable
// names a folder, and not at all otherwise (the ordinary test run). The
// report's numbers are so the test's own, never a second computation.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

namespace winnow::validation {

class ValidationTable {
 public:
  ValidationTable(std::string name, std::vector<std::string> columns)
      : name_(std::move(name)), columns_(std::move(columns)) {}
  ValidationTable(const ValidationTable&) = delete;
  ValidationTable& operator=(const ValidationTable&) = delete;
  ~ValidationTable() { write(); }

  // One row: one value per column, in the columns' order.
  void add(std::vector<double> row) { rows_.push_back(std::move(row)); }

  // The folder tables go to, or empty when none is asked for.
  static std::string folder() {
    const char* out = std::getenv("WINNOW_VALIDATION_OUT");
    return out ? std::string(out) : std::string();
  }

 private:
  void write() const {
    const std::string dir = folder();
    if (dir.empty()) return;
    const std::string path = dir + "/" + name_ + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "validation table %s: cannot write %s\n", name_.c_str(), path.c_str());
      return;
    }
    for (std::size_t c = 0; c < columns_.size(); ++c) std::fprintf(f, "%s%s", c ? "," : "", columns_[c].c_str());
    std::fprintf(f, "\n");
    for (const std::vector<double>& row : rows_) {
      for (std::size_t c = 0; c < row.size(); ++c) std::fprintf(f, "%s%.17g", c ? "," : "", row[c]);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }

  std::string name_;
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

}  // namespace winnow::validation
