#include "core/machine_memory.hpp"

#include <unistd.h>

#include <fmt/format.h>

namespace winnow {

std::uint64_t machine_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  const std::uint64_t bytes = pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : 0;
#ifdef WINNOW_FUZZ_MEMORY_BYTES
  // The fuzz build (fuzz/CMakeLists.txt) pretends the machine is small, so
  // that the readers' own estimates refuse what libFuzzer's allocation limit
  // would otherwise report as a finding.
  return bytes < std::uint64_t(WINNOW_FUZZ_MEMORY_BYTES) ? bytes : std::uint64_t(WINNOW_FUZZ_MEMORY_BYTES);
#else
  return bytes;
#endif
}

namespace {

std::string gigabytes(double bytes) { return fmt::format("{:.3g} GB", bytes / 1e9); }

}  // namespace

std::string memory_shortfall(double bytes, const std::string& how, double memory) {
  const double have = memory > 0.0 ? memory : double(machine_memory_bytes());
  if (have <= 0.0 || bytes <= have) return "";
  return fmt::format("needs about {} of memory ({}), more than this machine's {}", gigabytes(bytes), how,
                     gigabytes(have));
}

}  // namespace winnow
