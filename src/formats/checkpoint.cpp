#include "formats/checkpoint.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <set>
#include <type_traits>

#include "core/memory_usage.hpp"
#include "dem/neighbor_list_fields.hpp"
#include "formats/atomic_file.hpp"
#include "formats/section_file.hpp"

namespace winnow {

namespace {

// The DEM checkpoint's kind of section file (docs/checkpoint-format.md).
constexpr SectionFileKind kDemCheckpoint{"WINNOWCK", checkpoint_format_version, "Winnow checkpoint"};

static_assert(sizeof(MeshContactSlot) == 80, "docs/checkpoint-format.md documents an 80-byte mesh slot");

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
  SectionWriter w(kDemCheckpoint);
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
  for (const DemStateView::ListSection& l : s.list) w.section(l.section, l.array);
  w.section("w.slot", s.wall_slot);
  w.section("w.shear", s.wall_shear);
  w.section("w.rolling", s.wall_rolling);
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

void read_spheres(SectionReader& r, HostParticles& p) {
  p.pos = r.get<Vec3>("p.pos");
  p.vel = r.get<Vec3>("p.vel");
  p.omega = r.get<Vec3>("p.omega");
  p.radius = r.get<double>("p.radius");
  p.material = r.get<int>("p.material");
  p.id = r.get<std::int64_t>("p.id");
  for (std::size_t len : {p.vel.size(), p.omega.size(), p.radius.size(), p.material.size(), p.id.size()})
    if (len != p.pos.size()) r.fail("the particle sections differ in length");
}

// The wall springs: w.shear and w.rolling, or (written before they were
// split) w.history, both springs of each contact side by side.
void read_wall_springs(SectionReader& r, WallContactsState& w) {
  if (r.has("w.shear")) {
    w.shear = r.get<Vec3>("w.shear");
    w.rolling = r.get<Vec3>("w.rolling");
    return;
  }
  const std::vector<ContactHistory> both = r.get<ContactHistory>("w.history");
  w.shear.resize(both.size());
  w.rolling.resize(both.size());
  for (std::size_t k = 0; k < both.size(); ++k) {
    w.shear[k] = both[k].shear;
    w.rolling[k] = both[k].rolling_torque;
  }
}

// The reverse order of a checkpoint written before it was saved (each
// pair's slot instead, nl.rev_slot): the pair at each slot, once each
// pair's slot is checked to lie in its partner's range and to be its own.
std::vector<int> pairs_at_slots(SectionReader& r, const NeighborListState& l, const std::vector<int>& slot) {
  const std::size_t m = l.partner.size();
  if (slot.size() != m) r.fail("the reverse slots differ in length from the pairs");
  std::vector<int> pair(m, -1);
  for (std::size_t k = 0; k < m; ++k) {
    const int q = slot[k], j = l.partner[k];
    if (q < l.reverse_start[std::size_t(j)] || q >= l.reverse_start[std::size_t(j) + 1] || pair[std::size_t(q)] >= 0)
      r.fail("a pair's reverse slot is outside its partner's range or shared with another pair");
    pair[std::size_t(q)] = int(k);
  }
  return pair;
}

}  // namespace

HostParticles read_checkpoint_spheres(const std::string& path) {
  SectionReader r(kDemCheckpoint, path, kSphereSections);
  r.parse();
  HostParticles p;
  read_spheres(r, p);
  return p;
}

DemState read_checkpoint(const std::string& path) {
  SectionReader r(kDemCheckpoint, path);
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
  for (std::size_t len : {p.force.size(), p.torque.size(), p.mass.size()})
    if (len != n) r.fail("the particle sections differ in length");
  for (std::size_t len : {p.ext_force.size(), p.ext_torque.size()})  // empty: none held (zero)
    if (len != n && len != 0) r.fail("the particle sections differ in length");
  NeighborListState& l = s.list;
  for_each_list_field(l, [&](const char* section, auto& field, ListFieldLength) {
    // Before the partners' forces were stored by pair, a checkpoint held
    // each pair's slot (nl.rev_slot) instead: inverted once checked.
    if (static_cast<const void*>(&field) == &l.reverse_pair && !r.has(section) && r.has("nl.rev_slot")) return;
    field = r.get<typename std::decay_t<decltype(field)>::value_type>(section);
  });
  const std::vector<int> reverse_slot = r.has("nl.rev_slot") ? r.get<int>("nl.rev_slot") : std::vector<int>{};
  if (r.has("w.slot")) s.walls.slot = r.get<int>("w.slot");  // absent before slots: one per particle
  read_wall_springs(r, s.walls);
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
  // No run writes a non-finite state (the drivers stop first), so a file
  // that holds one is damaged: refused before any kernel sees it (found by
  // fuzz/readers/checkpoint_fuzz.cpp: a NaN position reached the feed's
  // overlap grid).
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = p.pos[i], v = p.vel[i], w = p.omega[i];
    if (!std::isfinite(x.x + x.y + x.z) || !std::isfinite(v.x + v.y + v.z) || !std::isfinite(w.x + w.y + w.z))
      r.fail(fmt::format("particle {} (id {}) has a non-finite position, velocity or spin", i, p.id[i]));
    if (!(p.radius[i] > 0.0 && std::isfinite(p.radius[i])) || !(p.mass[i] > 0.0 && std::isfinite(p.mass[i])))
      r.fail(fmt::format("particle {} (id {}) has radius {} and mass {}; both must be positive", i, p.id[i],
                         p.radius[i], p.mass[i]));
  }
  // Indices must stay inside the arrays they index.
  const std::size_t m = l.partner.size();
  for (int j : l.partner)
    if (j < 0 || std::size_t(j) >= n) r.fail("a neighbour index is out of range");
  for (const std::vector<int>* rows : {&l.row_start, &l.reverse_start}) {
    if (rows->size() != n + 1 || rows->front() != 0 || std::size_t(rows->back()) != m)
      r.fail("the neighbour-list rows do not match the pair count");
    for (std::size_t i = 0; i < n; ++i)
      if ((*rows)[i] > (*rows)[i + 1]) r.fail("the neighbour-list rows are not ordered");
  }
  if (!reverse_slot.empty()) l.reverse_pair = pairs_at_slots(r, l, reverse_slot);
  // The reverse order names each pair once, in its partner's range: each
  // particle sums the forces on it through it.
  if (l.reverse_pair.size() != m) r.fail("the reverse order differs in length from the pairs");
  std::vector<std::uint8_t> listed(m, 0);
  for (std::size_t j = 0; j < n; ++j)
    for (int q = l.reverse_start[j]; q < l.reverse_start[j + 1]; ++q) {
      const int k = l.reverse_pair[std::size_t(q)];
      if (k < 0 || std::size_t(k) >= m || l.partner[std::size_t(k)] != int(j) || listed[std::size_t(k)]++)
        r.fail("the reverse order names a pair outside its partner's range, or twice");
    }
  return s;
}

}  // namespace winnow
