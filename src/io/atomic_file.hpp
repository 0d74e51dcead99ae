#pragma once
// Writing a whole file so that a reader (or a crash) never sees half of it:
// the bytes go to PATH.tmp, which is renamed over PATH.
#include <cstddef>
#include <functional>
#include <string>

namespace winnow {

// `synced` also fsyncs the file and its folder, so the new content survives a
// power loss (checkpoints); `buffered` leaves that to the OS (VTK frames).
enum class Durability { buffered, synced };

// Called as the bytes go out (every 64 MiB and at the end): bytes written
// so far, and in all.
using WriteProgress = std::function<void(std::size_t written, std::size_t total)>;

void write_file_atomically(const std::string& path, const std::string& bytes, Durability durability,
                           const WriteProgress& progress = {});

}  // namespace winnow
