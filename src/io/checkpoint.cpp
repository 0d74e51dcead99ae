#include "io/checkpoint.hpp"

#include "core/device_memory.hpp"
#include "io/atomic_file.hpp"
#include "io/memory_usage.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <fmt/format.h>
#include <map>
#include <set>
#include <memory>

namespace winnow {

namespace {

constexpr char magic[8] = {'W', 'I', 'N', 'N', 'O', 'W', 'C', 'K'};
constexpr std::size_t tag_bytes = 16;

// Little-endian layout is the machine's own (x86-64 and CUDA hosts); the
// reader checks the magic, which a big-endian writer would not match.
// FNV-1a, 64 bit, continued over more bytes (the checkpoint's checksum).
std::uint64_t fnv1a64_update(std::uint64_t h, const unsigned char* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}
constexpr std::uint64_t fnv1a64_start = 14695981039346656037ull;

class Writer {
 public:
  // Records a section; its bytes are read by write_to(), so the array must
  // live until then (device arrays are copied to the host a chunk at a time).
  void section(const char* tag, const StateArray& a) { pending_.push_back({tag, a}); }
  template <class T>
  void section(const char* tag, const std::vector<T>& v) {
    section(tag, StateArray::of(v));
  }
  // A temporary is kept here until write_to().
  template <class T>
  void section(const char* tag, std::vector<T>&& v) {
    auto kept = std::make_shared<std::vector<T>>(std::move(v));
    kept_.push_back(kept);
    section(tag, *kept);
  }
  std::size_t bytes() const {
    std::size_t total = sizeof magic + 2 * sizeof(std::uint32_t) + sizeof(std::uint64_t);
    for (const Pending& p : pending_) total += tag_bytes + 2 * sizeof(std::uint64_t) + p.a.element_size * p.a.count;
    return total;
  }
  // The file: the header (magic, version, section count), each section
  // (tag, element size, count, data), the checksum; streamed, so that a
  // checkpoint of gigabytes is not held twice in memory: host arrays are
  // written where they are, device arrays through one 64 MB host buffer.
  // `progress` is called with the bytes written so far.
  template <class F>
  void write_to(AtomicFile& f, F&& progress) {
    const std::uint32_t version = checkpoint_format_version, sections = std::uint32_t(pending_.size());
    put(f, magic, sizeof magic);
    put(f, &version, sizeof version);
    put(f, &sections, sizeof sections);
    constexpr std::size_t chunk = std::size_t(64) << 20;
    std::vector<unsigned char> staging;
    for (const Pending& p : pending_) {
      char t[tag_bytes] = {};  // NUL-padded; tags are at most 15 characters
      std::memcpy(t, p.tag, strnlen(p.tag, tag_bytes - 1));
      put(f, t, tag_bytes);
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
        progress(f.written());
      }
    }
    const std::uint64_t sum = hash_;
    f.write(&sum, sizeof sum);
  }

 private:
  struct Pending {
    const char* tag;
    StateArray a;
  };
  void put(AtomicFile& f, const void* p, std::size_t n) {
    f.write(p, n);
    hash_ = fnv1a64_update(hash_, static_cast<const unsigned char*>(p), n);
  }
  std::vector<Pending> pending_;
  std::vector<std::shared_ptr<const void>> kept_;
  std::uint64_t hash_ = fnv1a64_start;
};

// Reads a checkpoint section by section, checking the checksum as it goes;
// keeps the sections `keep` names (all when it is empty), so that a reader
// of the particles alone does not hold the contact history.
class Reader {
 public:
  Reader(std::string path, std::set<std::string> keep = {}) : path_(std::move(path)), keep_(std::move(keep)) {}

  void parse() {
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

  // The section's values (moved out: each is taken once).
  template <class T>
  std::vector<T> get(const char* tag) {
    auto it = sections_.find(tag);
    if (it == sections_.end()) fail(fmt::format("section '{}' is missing", tag));
    const Section& s = it->second;
    if (s.element_size != sizeof(T))
      fail(fmt::format("section '{}' holds {}-byte values, expected {}", tag, s.element_size, sizeof(T)));
    std::vector<T> v(s.count);
    if (s.count > 0) std::memcpy(v.data(), s.data.data(), s.count * sizeof(T));  // an empty vector's data() may be null
    sections_.erase(it);
    return v;
  }

  bool has(const char* tag) const { return sections_.count(tag) != 0; }

  [[noreturn]] void fail(const std::string& why) const {
    throw CheckpointError(fmt::format("cannot restart from {}: {}", path_, why));
  }

 private:
  struct Section {
    std::uint64_t element_size = 0, count = 0;
    std::vector<unsigned char> data;
  };

  // Reads n bytes (into `to`, or hashed and dropped when it is null).
  bool take(std::FILE* f, unsigned char* to, std::size_t n) {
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

  void parse(std::FILE* f) {
    std::fseek(f, 0, SEEK_END);
    file_bytes_ = std::size_t(std::ftell(f));
    std::fseek(f, 0, SEEK_SET);
    const std::size_t header = sizeof magic + 8, trailer = 8;
    unsigned char head[sizeof magic + 8];
    if (file_bytes_ < header + trailer || !take(f, head, header) || std::memcmp(head, magic, sizeof magic) != 0)
      fail("not a Winnow checkpoint (no WINNOWCK header)");
    std::uint32_t version, sections;
    std::memcpy(&version, head + 8, 4);
    std::memcpy(&sections, head + 12, 4);
    if (version != checkpoint_format_version)
      fail(fmt::format("format version {}; this Winnow reads version {}", version, checkpoint_format_version));
    const std::size_t end = file_bytes_ - trailer;
    std::size_t at = header;
    for (std::uint32_t s = 0; s < sections; ++s) {
      unsigned char h[tag_bytes + 16];
      if (end - at < tag_bytes + 16 || !take(f, h, sizeof h)) fail(truncated(s));
      const std::string tag(reinterpret_cast<const char*>(h), strnlen(reinterpret_cast<const char*>(h), tag_bytes));
      Section sec;
      std::memcpy(&sec.element_size, h + tag_bytes, 8);
      std::memcpy(&sec.count, h + tag_bytes + 8, 8);
      at += tag_bytes + 16;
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

  std::string truncated(std::uint32_t s) const {
    return fmt::format("truncated or damaged in section {} ({} bytes in the file)", s + 1, file_bytes_);
  }
  std::string path_;
  std::set<std::string> keep_, seen_;
  std::size_t file_bytes_ = 0;
  std::uint64_t hash_ = fnv1a64_start;
  std::map<std::string, Section> sections_;
};

}  // namespace

std::uint64_t fnv1a64(const unsigned char* data, std::size_t n) { return fnv1a64_update(fnv1a64_start, data, n); }

static_assert(sizeof(MeshContactSlot) == 80, "docs/checkpoint-format.md documents an 80-byte mesh slot");

namespace {

// The progress of one large checkpoint write, on `log`.
class WriteReport {
 public:
  WriteReport(std::FILE* log, const std::string& path) : log_(log), path_(path), start_(now()), last_(start_) {}
  void encoded(std::size_t bytes) {
    on_ = log_ && bytes > (std::size_t(256) << 20);
    if (on_) std::fprintf(log_, "checkpoint: writing %s to %s\n", format_bytes(double(bytes)).c_str(), path_.c_str());
  }
  void written(std::size_t done, std::size_t total) {
    if (!on_ || done == total || now() - last_ < 2.0) return;
    last_ = now();
    std::fprintf(log_, "checkpoint: %.0f%% of %s, %.1f s\n", 100.0 * double(done) / double(total),
                 format_bytes(double(total)).c_str(), last_ - start_);
    std::fflush(log_);
  }
  void finished(std::size_t bytes) const {
    if (!on_) return;
    const double t = now() - start_;
    std::fprintf(log_, "checkpoint: %s in %.1f s (%.0f MB/s, synced to disk)\n", format_bytes(double(bytes)).c_str(), t,
                 1e-6 * double(bytes) / t);
    std::fflush(log_);
  }

 private:
  static double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  std::FILE* log_;
  std::string path_;
  double start_, last_;
  bool on_ = false;
};

}  // namespace

void write_checkpoint(const std::string& path, const DemState& s, std::FILE* log) {
  write_checkpoint(path, view_of(s), log);
}

void write_checkpoint(const std::string& path, const DemStateView& s, std::FILE* log) {
  WriteReport report(log, path);
  Writer w;
  w.section("meta.f64", std::vector<double>{s.time, s.time_step});
  w.section("meta.i64", std::vector<std::int64_t>{s.steps, s.rebuilds, s.n_walls, s.next_id});
  w.section("p.pos", s.pos);
  w.section("p.vel", s.vel);
  w.section("p.omega", s.omega);
  w.section("p.force", s.force);
  w.section("p.torque", s.torque);
  w.section("p.ext_force", s.ext_force);
  w.section("p.ext_torque", s.ext_torque);
  w.section("p.radius", s.radius);
  w.section("p.mass", s.mass);
  w.section("p.material", s.material);
  w.section("p.id", s.id);
  w.section("nl.pos_at_build", s.pos_at_build);
  w.section("nl.row_start", s.row_start);
  w.section("nl.partner", s.partner);
  w.section("nl.rev_start", s.reverse_start);
  w.section("nl.rev_pair", s.reverse_pair);
  w.section("nl.rev_slot", s.reverse_slot);
  w.section("nl.partner_id", s.partner_id);
  w.section("nl.shear", s.shear);
  w.section("nl.rolling", s.rolling_spring);
  w.section("nl.force_j", s.force_on_j);
  w.section("nl.torque_j", s.torque_on_j);
  w.section("nl.touching", s.touching);
  w.section("w.history", s.wall_history);
  w.section("w.active", s.wall_active);
  w.section("w.mesh_slots", s.mesh_slots);
  w.section("out.count", s.outlet_count);
  w.section("out.mass", s.outlet_mass);
  w.section("w.positions", s.wall_positions);
  std::string joined;
  for (const std::string& ins : s.insertion_states) joined += ins + '\n';
  w.section("ins.state", std::vector<char>(joined.begin(), joined.end()));
  if (s.fluid_present) {
    w.section("f.host_cell", s.host_cell);
    w.section("f.drag", s.drag_force);
    w.section("f.velocity", s.fluid_velocity);
    w.section("f.drag_k", s.drag_coefficient);
    w.section("f.void_frac", s.void_fraction);
  }
  const std::size_t bytes = w.bytes();
  report.encoded(bytes);
  AtomicFile f(path);
  w.write_to(f, [&](std::size_t done) { report.written(done, bytes); });
  f.commit(Durability::synced);
  report.finished(bytes);
}

namespace {

// The sections a sphere is made of (what read_checkpoint_spheres keeps).
const std::set<std::string> kSphereSections = {"p.pos", "p.vel", "p.omega", "p.radius", "p.material", "p.id"};

void read_spheres(Reader& r, HostParticles& p) {
  p.pos = r.get<Vec3>("p.pos");
  p.vel = r.get<Vec3>("p.vel");
  p.omega = r.get<Vec3>("p.omega");
  p.radius = r.get<double>("p.radius");
  p.material = r.get<int>("p.material");
  p.id = r.get<std::int64_t>("p.id");
  for (std::size_t len : {p.vel.size(), p.omega.size(), p.radius.size(), p.material.size(), p.id.size()})
    if (len != p.pos.size()) r.fail("the particle sections differ in length");
}

}  // namespace

HostParticles read_checkpoint_spheres(const std::string& path) {
  Reader r(path, kSphereSections);
  r.parse();
  HostParticles p;
  read_spheres(r, p);
  return p;
}

DemState read_checkpoint(const std::string& path) {
  Reader r(path);
  r.parse();
  DemState s;
  const std::vector<double> mf = r.get<double>("meta.f64");
  const std::vector<std::int64_t> mi = r.get<std::int64_t>("meta.i64");
  if (mf.size() != 2 || mi.size() != 4) r.fail("the meta sections have the wrong length");
  s.time = mf[0];
  s.time_step = mf[1];
  s.steps = long(mi[0]);
  s.list.rebuilds = long(mi[1]);
  s.walls.n_walls = int(mi[2]);
  s.next_id = mi[3];
  HostParticles& p = s.particles;
  read_spheres(r, p);
  p.force = r.get<Vec3>("p.force");
  p.torque = r.get<Vec3>("p.torque");
  p.ext_force = r.get<Vec3>("p.ext_force");
  p.ext_torque = r.get<Vec3>("p.ext_torque");
  p.mass = r.get<double>("p.mass");
  const std::size_t n = p.size();
  for (std::size_t len : {p.force.size(), p.torque.size(), p.ext_force.size(), p.ext_torque.size(), p.mass.size()})
    if (len != n) r.fail("the particle sections differ in length");
  NeighborListState& l = s.list;
  l.pos_at_build = r.get<Vec3>("nl.pos_at_build");
  l.row_start = r.get<int>("nl.row_start");
  l.partner = r.get<int>("nl.partner");
  l.reverse_start = r.get<int>("nl.rev_start");
  l.reverse_pair = r.get<int>("nl.rev_pair");
  l.reverse_slot = r.get<int>("nl.rev_slot");
  l.partner_id = r.get<std::int64_t>("nl.partner_id");
  l.shear = r.get<Vec3>("nl.shear");
  l.rolling_spring = r.get<Vec3>("nl.rolling");
  l.force_on_j = r.get<Vec3>("nl.force_j");
  l.torque_on_j = r.get<Vec3>("nl.torque_j");
  l.touching = r.get<std::uint8_t>("nl.touching");
  s.walls.history = r.get<ContactHistory>("w.history");
  s.walls.active = r.get<std::uint64_t>("w.active");
  s.walls.mesh_slots = r.get<MeshContactSlot>("w.mesh_slots");
  const std::vector<std::int64_t> taken = r.get<std::int64_t>("out.count");
  s.outlet_count.assign(taken.begin(), taken.end());
  s.outlet_mass = r.get<double>("out.mass");
  s.wall_positions = r.get<Vec3>("w.positions");
  const std::vector<char> joined = r.get<char>("ins.state");
  std::string one;
  for (char ch : joined) {
    if (ch != '\n') {
      one += ch;
      continue;
    }
    s.insertion_states.push_back(one);
    one.clear();
  }
  if (r.has("f.drag")) {  // written by a coupled server
    FluidForceState& f = s.fluid;
    f.present = true;
    f.host_cell = r.get<int>("f.host_cell");
    f.drag_force = r.get<Vec3>("f.drag");
    f.fluid_velocity = r.get<Vec3>("f.velocity");
    f.drag_coefficient = r.get<double>("f.drag_k");
    f.void_fraction = r.get<double>("f.void_frac");
    for (std::size_t len : {f.host_cell.size(), f.drag_force.size(), f.fluid_velocity.size(),
                            f.drag_coefficient.size(), f.void_fraction.size()})
      if (len != n) r.fail("the fluid-force sections differ in length from the particles");
  }
  // Indices must stay inside the arrays they index.
  const std::size_t m = l.partner.size();
  for (int j : l.partner)
    if (j < 0 || std::size_t(j) >= n) r.fail("a neighbour index is out of range");
  for (int q : l.reverse_pair)
    if (q < 0 || std::size_t(q) >= m) r.fail("a reverse-pair index is out of range");
  for (int q : l.reverse_slot)
    if (q < 0 || std::size_t(q) >= m) r.fail("a reverse-slot index is out of range");
  for (const std::vector<int>* rows : {&l.row_start, &l.reverse_start}) {
    if (rows->size() != n + 1 || rows->front() != 0 || std::size_t(rows->back()) != m)
      r.fail("the neighbour-list rows do not match the pair count");
    for (std::size_t i = 0; i < n; ++i)
      if ((*rows)[i] > (*rows)[i + 1]) r.fail("the neighbour-list rows are not ordered");
  }
  return s;
}

}  // namespace winnow
