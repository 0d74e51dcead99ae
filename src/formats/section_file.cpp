#include "formats/section_file.hpp"

#include <algorithm>
#include <cerrno>
#include <fmt/format.h>

#include "core/device_memory.hpp"

namespace winnow {

namespace {

constexpr std::size_t kMagicBytes = 8, kTagBytes = 16;

}  // namespace

// Little-endian layout is the machine's own (x86-64 and CUDA hosts); the
// reader checks the magic, which a big-endian writer would not match.
std::uint64_t fnv1a64_update(std::uint64_t h, const unsigned char* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t fnv1a64(const unsigned char* data, std::size_t n) { return fnv1a64_update(fnv1a64_start, data, n); }

std::size_t SectionWriter::bytes() const {
  std::size_t total = kMagicBytes + 2 * sizeof(std::uint32_t) + sizeof(std::uint64_t);
  for (const Pending& p : pending_) total += kTagBytes + 2 * sizeof(std::uint64_t) + p.a.element_size * p.a.count;
  return total;
}

void SectionWriter::put(AtomicFile& f, const void* p, std::size_t n) {
  f.write(p, n);
  hash_ = fnv1a64_update(hash_, static_cast<const unsigned char*>(p), n);
}

void SectionWriter::write_to(AtomicFile& f, const std::function<void(std::size_t)>& progress) {
  const std::uint32_t version = kind_.version, sections = std::uint32_t(pending_.size());
  put(f, kind_.magic, kMagicBytes);
  put(f, &version, sizeof version);
  put(f, &sections, sizeof sections);
  constexpr std::size_t chunk = std::size_t(64) << 20;
  std::vector<unsigned char> staging;
  for (const Pending& p : pending_) {
    char t[kTagBytes] = {};  // NUL-padded; tags are at most 15 characters
    std::memcpy(t, p.tag.data(), std::min(p.tag.size(), kTagBytes - 1));
    put(f, t, kTagBytes);
    const std::uint64_t size = p.a.element_size, count = p.a.count;
    put(f, &size, sizeof size);
    put(f, &count, sizeof count);
    const auto* data = static_cast<const unsigned char*>(p.a.data);
    for (std::size_t at = 0, n = size * count; at < n; at += chunk) {
      const std::size_t len = std::min(chunk, n - at);
      if (p.a.on_device) {
        staging.resize(std::max(staging.size(), len));
        copy_device_to_host(staging.data(), data + at, len);
        put(f, staging.data(), len);
      } else {
        put(f, data + at, len);
      }
      if (progress) progress(f.written());
    }
  }
  const std::uint64_t sum = hash_;
  f.write(&sum, sizeof sum);
}

void SectionReader::fail(const std::string& why) const {
  throw CheckpointError(fmt::format("cannot restart from {}: {}", path_, why));
}

void SectionReader::parse() {
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (!f) throw CheckpointError(fmt::format("cannot restart from {}: {}", path_, std::strerror(errno)));
  try {
    parse(f);
  } catch (...) {
    std::fclose(f);
    throw;
  }
  std::fclose(f);
}

// Reads n bytes (into `to`, or hashed and dropped when it is null).
bool SectionReader::take(std::FILE* f, unsigned char* to, std::size_t n) {
  unsigned char scratch[1 << 16];
  while (n > 0) {
    const std::size_t want = to ? n : std::min(n, sizeof scratch);
    unsigned char* into = to ? to : scratch;
    if (std::fread(into, 1, want, f) != want) return false;
    hash_ = fnv1a64_update(hash_, into, want);
    if (to) to += want;
    n -= want;
  }
  return true;
}

void SectionReader::parse(std::FILE* f) {
  std::fseek(f, 0, SEEK_END);
  file_bytes_ = std::size_t(std::ftell(f));
  std::fseek(f, 0, SEEK_SET);
  const std::size_t header = kMagicBytes + 8, trailer = 8;
  unsigned char head[kMagicBytes + 8];
  if (file_bytes_ < header + trailer || !take(f, head, header) || std::memcmp(head, kind_.magic, kMagicBytes) != 0)
    fail(fmt::format("not a {} (no {:.8s} header)", kind_.what, kind_.magic));
  std::uint32_t version, sections;
  std::memcpy(&version, head + 8, 4);
  std::memcpy(&sections, head + 12, 4);
  if (version != kind_.version)
    fail(fmt::format("format version {}; this Winnow reads version {}", version, kind_.version));
  const std::size_t end = file_bytes_ - trailer;
  std::size_t at = header;
  for (std::uint32_t s = 0; s < sections; ++s) {
    unsigned char h[kTagBytes + 16];
    if (end - at < kTagBytes + 16 || !take(f, h, sizeof h)) fail(truncated(s));
    const std::string tag(reinterpret_cast<const char*>(h), strnlen(reinterpret_cast<const char*>(h), kTagBytes));
    Section sec;
    std::memcpy(&sec.element_size, h + kTagBytes, 8);
    std::memcpy(&sec.count, h + kTagBytes + 8, 8);
    at += kTagBytes + 16;
    if (sec.element_size == 0 || sec.element_size > 256 || sec.count > (end - at) / sec.element_size)
      fail(truncated(s));
    const std::size_t n = sec.element_size * sec.count;
    const bool kept = keep_.empty() || keep_.count(tag);
    if (kept) sec.data.resize(n);
    if (!take(f, kept ? sec.data.data() : nullptr, n)) fail(truncated(s));
    at += n;
    if (!seen_.insert(tag).second) fail(fmt::format("section '{}' appears twice", tag));
    if (kept) sections_.emplace(tag, std::move(sec));
  }
  if (at != end) fail(fmt::format("{} unexpected bytes after the last section", end - at));
  const std::uint64_t computed = hash_;
  std::uint64_t stored = 0;
  if (std::fread(&stored, 1, trailer, f) != trailer) fail(truncated(sections));
  if (computed != stored) fail("checksum mismatch: the file is corrupt");
}

std::string SectionReader::truncated(std::uint32_t s) const {
  return fmt::format("truncated or damaged in section {} ({} bytes in the file)", s + 1, file_bytes_);
}

}  // namespace winnow
