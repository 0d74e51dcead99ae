#include "dem/wall_contacts.hpp"

#include <fmt/format.h>
#include <cstring>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "core/permute.hpp"

namespace winnow {

namespace {

// Slots 0 .. n-1 for particles 0 .. n-1 (each its own).
std::vector<int> identity_slots(std::size_t first, std::size_t n) {
  std::vector<int> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = int(first + i);
  return s;
}

}  // namespace

void WallContacts::set_walls(const std::vector<Wall>& walls, bool moving) {
  walls_move_ = moving;
  if (moving) return;
  // Static walls are placed again each step when a mesh moves: copy them
  // to the device only when they differ from the copy held.
  const bool same = walls.size() == walls_host_.size() &&
                    (walls.empty() || std::memcmp(walls.data(), walls_host_.data(), walls.size() * sizeof(Wall)) == 0);
  if (same) return;
  walls_host_ = walls;
  walls_.assign(walls);
}

void WallContacts::reset(std::size_t n_particles, int n_walls, bool meshes, bool rolling_springs) {
  n_ = n_particles;
  n_walls_ = n_walls;
  meshes_ = meshes;
  near_triangles_.clear();  // the grid's lookup until the next build
  rolling_springs_ = rolling_springs;
  mesh_slots.assign(std::vector<MeshContactSlot>(meshes ? kMeshContactSlots * n_particles : 0));
  const std::size_t slots = n_walls > 0 ? n_particles : 0;
  slot_.assign(n_walls > 0 ? identity_slots(0, n_particles) : std::vector<int>(n_particles, -1));
  shear.resize(std::size_t(n_walls) * slots);
  shear.fill_zero();
  rolling.resize(rolling_springs ? shear.size() : 0);
  rolling.fill_zero();
  active.resize(slots);
  active.fill_zero();
}

void WallContacts::restore(const WallContactsState& s, std::size_t n_particles) {
  if (s.mesh_slots.size() != (meshes_ ? kMeshContactSlots * n_particles : 0))
    throw std::invalid_argument("mesh-contact state does not match the particle count and the case's meshes");
  std::vector<int> slots = s.slot;
  std::vector<Vec3> springs = s.shear, rolls = s.rolling;
  if (slots.empty() && n_particles > 0) {
    // A state of before slots: one per particle, the springs stored wall by
    // wall ([wall * n + particle]); slots store them particle by particle.
    slots = s.n_walls > 0 ? identity_slots(0, n_particles) : std::vector<int>(n_particles, -1);
    const std::size_t nw = std::size_t(s.n_walls);
    for (std::size_t i = 0; i < n_particles; ++i)
      for (std::size_t w = 0; w < nw; ++w) {
        if (springs.size() == nw * n_particles) springs[i * nw + w] = s.shear[w * n_particles + i];
        if (rolls.size() == nw * n_particles) rolls[i * nw + w] = s.rolling[w * n_particles + i];
      }
  }
  if (slots.size() != n_particles)
    throw std::invalid_argument("wall-contact state does not match the particle count");
  // Slots are handed out in particle order (permute, grow): each once,
  // increasing, so no two particles share one.
  const std::size_t pool = s.active.size();
  long last = -1;
  for (int k : slots) {
    if (k < 0) continue;
    if (k <= last || std::size_t(k) >= pool)
      throw std::invalid_argument(fmt::format("wall-contact state: slot {} is out of order or beyond the {} held", k,
                                              pool));
    last = k;
  }
  if (springs.size() != std::size_t(s.n_walls) * pool || (!rolls.empty() && rolls.size() != springs.size()))
    throw std::invalid_argument("wall-contact state: the springs do not match the slots");
  if (!rolling_springs_) rolls.clear();  // nothing reads them
  else if (rolls.empty()) rolls.assign(springs.size(), Vec3{});
  mesh_slots.assign(s.mesh_slots);
  near_triangles_.clear();  // the grid's lookup until the next build
  n_ = n_particles;
  n_walls_ = s.n_walls;
  slot_.assign(slots);
  shear.assign(springs);
  rolling.assign(rolls);
  active.assign(s.active);
}

void WallContacts::grow(std::size_t n_new) {
  const std::size_t n_old = n_, added = n_new - n_old;
  n_ = n_new;
  if (meshes_) mesh_slots.append(std::vector<MeshContactSlot>(kMeshContactSlots * added));
  if (n_walls_ == 0) {
    slot_.append(std::vector<int>(added, -1));
    return;
  }
  // Until the next rebuild says which are near a wall, each new particle
  // gets a slot of its own.
  slot_.append(identity_slots(active.size(), added));
  shear.append(std::vector<Vec3>(std::size_t(n_walls_) * added));
  if (rolling_springs_) rolling.append(std::vector<Vec3>(std::size_t(n_walls_) * added));
  active.append(std::vector<std::uint64_t>(added, 0));
}

void WallContacts::list_appended(const Particles& p, std::size_t n_old, double skin) {
  if (!near_triangles_.listed()) return;
  if (near_triangles_.particles() == n_old) near_triangles_.list(p, n_old, mesh_view_, skin);
  else near_triangles_.clear();  // not the lists of the particles before: the grid until the next build
}

void WallContacts::permute(const DeviceArray<int>& order, std::size_t n_keep, const Particles& p, double skin,
                           bool at_build) {
  if (meshes_) permute_mesh_slots(order, n_keep);
  if (meshes_ && list_triangles_ && at_build) near_triangles_.list(p, 0, mesh_view_, skin);
  else if (near_triangles_.listed() && near_triangles_.particles() == order.size()) near_triangles_.permute(order, n_keep);
  else near_triangles_.clear();
  n_ = n_keep;
  if (n_walls_ == 0) {
    slot_.assign(std::vector<int>(n_keep, -1));
    return;
  }
  DeviceArray<int> near(n_keep), new_slot(n_keep);
  mark_near_walls(p, n_keep, skin, order, near);
  const std::size_t slots = std::size_t(exclusive_scan(near.data(), new_slot.data(), n_keep));
  move_slots(order, n_keep, near, new_slot, slots);
}

// near[k] = 1 for a particle (new order) that may touch a wall before the
// next rebuild: within its radius plus the skin of one (it moves less than
// half the skin meanwhile), or touching one last step (a cohesive contact
// holds at a gap, below the skin), or every particle while walls move.
void WallContacts::mark_near_walls(const Particles& p, std::size_t n_keep, double skin,
                                   const DeviceArray<int>& order, DeviceArray<int>& near) {
  int* nr = near.data();
  const int* o = order.data();
  const int* old_slot = slot_.data();
  const std::uint64_t* old_active = active.data();
  const Vec3* pos = p.pos.data();
  const double* radius = p.radius.data();
  const Wall* walls = walls_.data();
  const int n_walls = n_walls_;
  const bool all = walls_move_ || walls_.size() != std::size_t(n_walls);
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
    const int os = old_slot[o[k]];
    bool is_near = all || (os >= 0 && old_active[os] != 0);
    for (int w = 0; w < n_walls && !is_near; ++w) {
      Vec3 n;
      double overlap;
      is_near = wall_contact(walls[w], pos[k], radius[k] + skin, n, overlap);
    }
    nr[k] = is_near ? 1 : 0;
  });
}

// The new pool: particle k (new order) near a wall takes slot new_slot[k],
// with the springs and mask of its old slot if it had one.
void WallContacts::move_slots(const DeviceArray<int>& order, std::size_t n_keep, const DeviceArray<int>& near,
                              const DeviceArray<int>& new_slot, std::size_t slots) {
  DeviceArray<int> slot(n_keep);
  DeviceArray<Vec3> sh(std::size_t(n_walls_) * slots), ro(rolling_springs_ ? sh.size() : 0);
  DeviceArray<std::uint64_t> act(slots);
  int* sl = slot.data();
  Vec3* h = sh.data();
  Vec3* r = rolling_springs_ ? ro.data() : nullptr;
  std::uint64_t* a = act.data();
  const int* nr = near.data();
  const int* ns = new_slot.data();
  const int* o = order.data();
  const int* old_slot = slot_.data();
  const Vec3* old_h = shear.data();
  const Vec3* old_r = rolling.data();
  const std::uint64_t* old_a = active.data();
  const std::size_t nw = std::size_t(n_walls_);
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
    if (!nr[k]) {
      sl[k] = -1;
      return;
    }
    const int s = ns[k], os = old_slot[o[k]];
    sl[k] = s;
    a[s] = os >= 0 ? old_a[os] : 0;
    for (std::size_t w = 0; w < nw; ++w) {
      const std::size_t to = std::size_t(s) * nw + w, from = std::size_t(os) * nw + w;
      h[to] = os >= 0 ? old_h[from] : Vec3{};
      if (r) r[to] = os >= 0 ? old_r[from] : Vec3{};
    }
  });
  slot_.swap(slot);
  shear.swap(sh);
  rolling.swap(ro);
  active.swap(act);
}

void WallContacts::permute_mesh_slots(const DeviceArray<int>& order, std::size_t n_keep) {
  DeviceArray<MeshContactSlot> sorted(kMeshContactSlots * n_keep);
  const MeshContactSlot* src = mesh_slots.data();
  MeshContactSlot* dst = sorted.data();
  const int* o = order.data();
  parallel_for(kMeshContactSlots * n_keep, [=] WINNOW_HD(std::size_t k) {
    dst[k] = src[kMeshContactSlots * std::size_t(o[k / kMeshContactSlots]) + k % kMeshContactSlots];
  });
  mesh_slots.swap(sorted);
}

}  // namespace winnow
