#pragma once
// Writing a whole file so that a reader (or a crash) never sees half of it:
// the bytes go to PATH.tmp, which is renamed over PATH.
#include <string>

namespace winnow {

// `synced` also fsyncs the file and its folder, so the new content survives a
// power loss (checkpoints); `buffered` leaves that to the OS (VTK frames).
enum class Durability { buffered, synced };

void write_file_atomically(const std::string& path, const std::string& bytes, Durability durability);

}  // namespace winnow
