#pragma once
// The file layout shared by Winnow's checkpoints (docs/checkpoint-format.md):
// an 8-byte magic, a format version, a section count, sections (a 16-byte
// tag, element size, element count, the values) and an FNV-1a 64-bit hash
// of every byte before it. The DEM checkpoint (formats/checkpoint.hpp, WINNOWCK)
// and the built-in CFD solver's (formats/fluid_checkpoint.hpp, WINNOWCF) are
// both written and read through this one pair of classes.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/dem_state_view.hpp"
#include "formats/atomic_file.hpp"

namespace winnow {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// FNV-1a, 64 bit, over a byte range (the checksum), and continued over more.
std::uint64_t fnv1a64(const unsigned char* data, std::size_t n);
std::uint64_t fnv1a64_update(std::uint64_t h, const unsigned char* data, std::size_t n);
constexpr std::uint64_t fnv1a64_start = 14695981039346656037ull;

// What identifies one kind of section file: its magic (8 characters), the
// version this Winnow writes and reads, and what to call it in messages.
struct SectionFileKind {
  const char* magic;
  std::uint32_t version;
  const char* what;  // "Winnow checkpoint"
};

class SectionWriter {
 public:
  explicit SectionWriter(SectionFileKind kind) : kind_(kind) {}
  // Records a section; its bytes are read by write_to(), so the array must
  // live until then (device arrays are copied to the host a chunk at a time).
  void section(std::string tag, const StateArray& a) { pending_.push_back({std::move(tag), a}); }
  template <class T>
  void section(std::string tag, const std::vector<T>& v) {
    section(std::move(tag), StateArray::of(v));
  }
  // A temporary is kept here until write_to().
  template <class T>
  void section(std::string tag, std::vector<T>&& v) {
    auto kept = std::make_shared<std::vector<T>>(std::move(v));
    kept_.push_back(kept);
    section(std::move(tag), *kept);
  }
  std::size_t bytes() const;
  // The file, streamed, so that a checkpoint of gigabytes is not held twice
  // in memory: host arrays are written where they are, device arrays
  // through one 64 MB host buffer. `progress` (may be empty) is called with
  // the bytes written so far.
  void write_to(AtomicFile& f, const std::function<void(std::size_t)>& progress = {});

 private:
  struct Pending {
    std::string tag;
    StateArray a;
  };
  void put(AtomicFile& f, const void* p, std::size_t n);
  SectionFileKind kind_;
  std::vector<Pending> pending_;
  std::vector<std::shared_ptr<const void>> kept_;
  std::uint64_t hash_ = fnv1a64_start;
};

// Reads a section file section by section, checking the checksum as it
// goes; keeps the sections `keep` names (all when it is empty), so that a
// reader of the particles alone does not hold the contact history. Every
// refusal is a CheckpointError "cannot restart from PATH: why".
class SectionReader {
 public:
  SectionReader(SectionFileKind kind, std::string path, std::set<std::string> keep = {})
      : kind_(kind), path_(std::move(path)), keep_(std::move(keep)) {}

  void parse();

  // The section's values (moved out: each is taken once).
  template <class T>
  std::vector<T> get(const char* tag) {
    auto it = sections_.find(tag);
    if (it == sections_.end()) fail(std::string("section '") + tag + "' is missing");
    const Section& s = it->second;
    if (s.element_size != sizeof(T))
      fail(std::string("section '") + tag + "' holds " + std::to_string(s.element_size) + "-byte values, expected " +
           std::to_string(sizeof(T)));
    std::vector<T> v(s.count);
    if (s.count > 0) std::memcpy(v.data(), s.data.data(), s.count * sizeof(T));  // an empty vector's data() may be null
    sections_.erase(it);
    return v;
  }
  // One value of a section that must hold exactly `count`.
  template <class T>
  std::vector<T> get_exactly(const char* tag, std::size_t count) {
    std::vector<T> v = get<T>(tag);
    if (v.size() != count)
      fail(std::string("section '") + tag + "' has " + std::to_string(v.size()) + " values, expected " +
           std::to_string(count));
    return v;
  }

  bool has(const char* tag) const { return sections_.count(tag) != 0; }
  // The sections not yet taken by get(), and one of them as a view of its
  // bytes while this reader lives (tests rewrite files of older layouts so).
  std::vector<std::string> tags() const {
    std::vector<std::string> t;
    for (const auto& s : sections_) t.push_back(s.first);
    return t;
  }
  StateArray view(const std::string& tag) const {
    const Section& s = sections_.at(tag);
    return {s.data.data(), std::size_t(s.element_size), std::size_t(s.count), false};
  }

  [[noreturn]] void fail(const std::string& why) const;

 private:
  struct Section {
    std::uint64_t element_size = 0, count = 0;
    std::vector<unsigned char> data;
  };
  bool take(std::FILE* f, unsigned char* to, std::size_t n);
  void parse(std::FILE* f);
  std::string truncated(std::uint32_t s) const;

  SectionFileKind kind_;
  std::string path_;
  std::set<std::string> keep_, seen_;
  std::size_t file_bytes_ = 0;
  std::uint64_t hash_ = fnv1a64_start;
  std::map<std::string, Section> sections_;
};

}  // namespace winnow
