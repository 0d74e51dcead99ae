#pragma once
// Per-particle state of particle-wall contacts: the springs of each
// (wall, particle) contact and a bit mask of the walls a particle touched
// last step. Held only for the particles near a wall: at each
// neighbour-list rebuild a particle within its radius plus the skin of some
// wall gets a slot (its springs for every wall and its mask, in a pool of
// such slots); the others, which cannot reach a wall before the next
// rebuild (they move less than half the skin), get none and skip the wall
// tests. With moving walls every particle keeps a slot. In a large bed most
// particles are far from every wall, so this holds a few per cent of what
// one set of springs per particle per wall would (docs/performance.md).
#include <cstdint>
#include <vector>

#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_state.hpp"
#include "dem/dem_state_view.hpp"
#include "dem/mesh_near_triangles.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct WallContactsView {
  const int* slot;  // per particle: its slot in the pool, or -1 (no wall within reach)
  // Springs [slot * n_walls + wall]: tangential, and rolling (null unless
  // the elastic-plastic rolling model, the only one that reads it, is used).
  Vec3* shear;
  Vec3* rolling;
  std::uint64_t* active;    // per slot: bit w set: wall w (w < 64) touched the particle last step
  int n_walls;
  MeshContactSlot* mesh_slots;  // kMeshContactSlots per particle; null without mesh walls
  MeshNearTrianglesView mesh_near;  // each particle's nearby triangles; start null: the grid's lookup
};

class WallContacts {
 public:
  // `meshes`: keep triangle-mesh contact slots too; `rolling_springs`: keep
  // a rolling spring per wall contact (only the elastic-plastic rolling
  // model reads one: 144 bytes a slot with six walls). Every particle starts
  // with a slot; the first rebuild keeps those near a wall.
  void reset(std::size_t n_particles, int n_walls, bool meshes = false, bool rolling_springs = true);
  // Drops every particle, keeping the walls and meshes.
  void clear() { reset(0, n_walls_, meshes_, rolling_springs_); }
  // The walls where they are now and whether any moves: rebuilds test the
  // particles against them (a copy of static walls is kept; with moving
  // walls every particle keeps a slot, so none is needed).
  void set_walls(const std::vector<Wall>& walls, bool moving);
  // Lists each particle's nearby triangles of the (static) meshes at each
  // build from now on (MeshNearTriangles); the meshes must be binned for
  // the largest radius plus the skin. Until the first build, and after a
  // reset or restore until the next, the kernel looks up the grid: the same
  // contacts, bit for bit.
  void list_mesh_triangles(const MeshWallsView& meshes) {
    list_triangles_ = true;
    mesh_view_ = meshes;
  }
  bool lists_mesh_triangles() const { return list_triangles_; }
  // Follows a re-sort of the particles, new[k] = old[order[k]], keeping the
  // first n_keep of them (`p`, already sorted and cut), and gives a slot to
  // each particle within radius + skin of a wall (or to all, with moving
  // walls); a particle's springs move to its new slot. At a build
  // (`at_build`) the nearby triangles are listed afresh; at a compaction
  // the kept particles keep theirs.
  void permute(const DeviceArray<int>& order, std::size_t n_keep, const Particles& p, double skin, bool at_build);
  // Lists the nearby triangles of particles [n_old, n) appended since
  // (NeighborList::append_particles, after grow()).
  void list_appended(const Particles& p, std::size_t n_old, double skin);
  // Makes room for particles appended at the end (a slot each, no wall contact yet).
  void grow(std::size_t n_particles);
  WallContactsView view() {
    // Lists that do not hold every particle (between grow() and
    // list_appended()) are not used.
    const bool near = near_triangles_.listed() && near_triangles_.particles() == n_;
    return {slot_.data(), shear.data(),  rolling_springs_ ? rolling.data() : nullptr, active.data(), n_walls_,
            meshes_ ? mesh_slots.data() : nullptr, near ? near_triangles_.view() : MeshNearTrianglesView{}};
  }
  // The lists of nearby triangles (tests, diagnostics).
  const MeshNearTriangles& near_triangles() const { return near_triangles_; }
  WallContactsState save() const {
    return {n_walls_, slot_.to_host(), shear.to_host(), rolling.to_host(), active.to_host(), mesh_slots.to_host()};
  }
  // The same, as views of the device arrays (DemSystem::state_view).
  void add_to(DemStateView& v) const {
    v.n_walls = n_walls_;
    v.wall_slot = StateArray::of(slot_);
    v.wall_shear = StateArray::of(shear);
    v.wall_rolling = StateArray::of(rolling);
    v.wall_active = StateArray::of(active);
    v.mesh_slots = StateArray::of(mesh_slots);
  }
  // Throws std::invalid_argument if the state does not fit n_particles (a
  // state without slots is one of before slots: a slot per particle). Its
  // rolling springs are dropped if this keeps none, zero if it had none.
  void restore(const WallContactsState& s, std::size_t n_particles);
  int n_walls() const { return n_walls_; }
  // Building blocks of permute() (public: CUDA lambdas).
  void permute_mesh_slots(const DeviceArray<int>& order, std::size_t n_keep);
  void mark_near_walls(const Particles& p, std::size_t n_keep, double skin, const DeviceArray<int>& order,
                       DeviceArray<int>& near);
  void move_slots(const DeviceArray<int>& order, std::size_t n_keep, const DeviceArray<int>& near,
                  const DeviceArray<int>& new_slot, std::size_t slots);

 private:
  int n_walls_ = 0;
  bool meshes_ = false;
  bool rolling_springs_ = true;
  std::size_t n_ = 0;
  std::vector<Wall> walls_host_;
  DeviceArray<Wall> walls_;
  bool walls_move_ = false;
  DeviceArray<int> slot_;
  DeviceArray<Vec3> shear, rolling;  // rolling: empty unless rolling_springs_
  DeviceArray<std::uint64_t> active;
  DeviceArray<MeshContactSlot> mesh_slots;
  bool list_triangles_ = false;
  MeshWallsView mesh_view_;
  MeshNearTriangles near_triangles_;
};

}  // namespace winnow
