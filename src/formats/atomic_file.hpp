#pragma once
// Writing a whole file so that a reader (or a crash) never sees half of it:
// the bytes go to PATH.tmp, which is renamed over PATH.
#include <cstddef>
#include <string>

namespace winnow {

// `synced` also fsyncs the file and its folder, so the new content survives a
// power loss (checkpoints); `buffered` leaves that to the OS (VTK frames).
enum class Durability { buffered, synced };

void write_file_atomically(const std::string& path, const std::string& bytes, Durability durability);

// The same, written piece by piece (a checkpoint of gigabytes need not be
// held whole in memory): PATH.tmp until commit() renames it over PATH; a
// file never committed is removed. Throws std::runtime_error naming the
// file when the system refuses.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const void* data, std::size_t n);
  std::size_t written() const { return written_; }
  void commit(Durability durability);

 private:
  std::string path_, tmp_;
  int fd_ = -1;
  std::size_t written_ = 0;
};

}  // namespace winnow
