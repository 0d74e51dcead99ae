#include "formats/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>

namespace winnow {

AtomicFile::AtomicFile(const std::string& path) : path_(path), tmp_(path + ".tmp") {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp_, std::strerror(errno)));
}

AtomicFile::~AtomicFile() {
  if (fd_ < 0) return;
  ::close(fd_);
  std::remove(tmp_.c_str());
}

void AtomicFile::write(const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  for (std::size_t done = 0; done < n;) {
    const ssize_t w = ::write(fd_, p + done, n - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp_, std::strerror(errno)));
    done += std::size_t(w);
  }
  written_ += n;
}

void AtomicFile::commit(Durability durability) {
  const int fd = fd_;
  fd_ = -1;
  if ((durability == Durability::synced && ::fsync(fd) != 0) || ::close(fd) != 0) {
    std::remove(tmp_.c_str());
    throw std::runtime_error(fmt::format("cannot flush {} to disk: {}", tmp_, std::strerror(errno)));
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", tmp_, path_, std::strerror(errno)));
  if (durability != Durability::synced) return;
  // Make the rename itself durable.
  const std::string dir = std::filesystem::absolute(path_).parent_path().string();
  const int dfd = ::open(dir.c_str(), O_RDONLY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes, Durability durability) {
  AtomicFile f(path);
  f.write(bytes.data(), bytes.size());
  f.commit(durability);
}

}  // namespace winnow
