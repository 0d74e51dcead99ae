#pragma once
// Per-particle state of particle-wall contacts: the springs of each
// (wall, particle) contact and a bit mask of the walls a particle touched
// last step, so walls it is far from cost no memory traffic.
#include <cstdint>

#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_state.hpp"
#include "dem/dem_state_view.hpp"

namespace winnow {

struct WallContactsView {
  ContactHistory* history;  // [wall * n + particle]
  std::uint64_t* active;    // bit w set: wall w (w < 64) touched the particle last step
  int n_walls;
  MeshContactSlot* mesh_slots;  // kMeshContactSlots per particle; null without mesh walls
};

class WallContacts {
 public:
  // `meshes`: keep triangle-mesh contact slots too.
  void reset(std::size_t n_particles, int n_walls, bool meshes = false);
  // Drops every particle, keeping the walls and meshes.
  void clear() { reset(0, n_walls_, meshes_); }
  // Follows a re-sort of the particles, new[k] = old[order[k]], keeping the
  // first n_keep of them.
  void permute(const DeviceArray<int>& order, std::size_t n_keep);
  // Makes room for particles appended at the end (no wall contact yet).
  void grow(std::size_t n_particles);
  WallContactsView view() { return {history.data(), active.data(), n_walls_, meshes_ ? mesh_slots.data() : nullptr}; }
  WallContactsState save() const { return {n_walls_, history.to_host(), active.to_host(), mesh_slots.to_host()}; }
  // The same, as views of the device arrays (DemSystem::state_view).
  void add_to(DemStateView& v) const {
    v.n_walls = n_walls_;
    v.wall_history = StateArray::of(history);
    v.wall_active = StateArray::of(active);
    v.mesh_slots = StateArray::of(mesh_slots);
  }
  // Throws std::invalid_argument if the state does not fit n_particles.
  void restore(const WallContactsState& s, std::size_t n_particles);
  int n_walls() const { return n_walls_; }
  // Building block of permute() (public: CUDA lambdas).
  void permute_mesh_slots(const DeviceArray<int>& order, std::size_t n_keep);

 private:
  int n_walls_ = 0;
  bool meshes_ = false;
  std::size_t n_ = 0;
  DeviceArray<ContactHistory> history;
  DeviceArray<std::uint64_t> active;
  DeviceArray<MeshContactSlot> mesh_slots;
};

}  // namespace winnow
