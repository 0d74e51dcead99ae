#pragma once
// What the reader fuzzers share: the readers take a path, so each input is
// written to a file in this process's own scratch folder first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace winnow::fuzz {

// The scratch folder of this fuzzing process (libFuzzer's -jobs/-workers run
// several at once): $TMPDIR/winnow_fuzz_<pid>.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("winnow_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes `size` bytes to scratch_dir()/name and returns its path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

// The folder libFuzzer's seeds are generated into (run_reader_fuzz.sh sets
// WINNOW_FUZZ_SEEDS); empty when unset.
inline std::string seed_dir() {
  const char* d = std::getenv("WINNOW_FUZZ_SEEDS");
  if (d == nullptr || *d == '\0') return "";
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace winnow::fuzz
