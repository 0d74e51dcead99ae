#include "io/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <stdexcept>
#include <unistd.h>

namespace winnow {

void write_file_atomically(const std::string& path, const std::string& bytes, Durability durability,
                           const WriteProgress& progress) {
  constexpr std::size_t chunk = std::size_t(64) << 20;
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  std::size_t done = 0, report_at = chunk;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, std::min(chunk, bytes.size() - done));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(err)));
    }
    done += std::size_t(w);
    if (progress && (done >= report_at || done == bytes.size())) {
      progress(done, bytes.size());
      report_at = done + chunk;
    }
  }
  if ((durability == Durability::synced && ::fsync(fd) != 0) || ::close(fd) != 0)
    throw std::runtime_error(fmt::format("cannot flush {} to disk: {}", tmp, std::strerror(errno)));
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(fmt::format("cannot rename {} to {}: {}", tmp, path, std::strerror(errno)));
  if (durability != Durability::synced) return;
  // Make the rename itself durable.
  const std::string dir = std::filesystem::absolute(path).parent_path().string();
  const int dfd = ::open(dir.c_str(), O_RDONLY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace winnow
