#include "dem/wall_contacts.hpp"

#include <stdexcept>

#include "core/parallel_for.hpp"
#include "core/permute.hpp"

namespace winnow {

void WallContacts::reset(std::size_t n_particles, int n_walls, bool meshes) {
  n_ = n_particles;
  n_walls_ = n_walls;
  meshes_ = meshes;
  mesh_slots.assign(std::vector<MeshContactSlot>(meshes ? kMeshContactSlots * n_particles : 0));
  history.resize(std::size_t(n_walls) * n_particles);
  history.fill_zero();
  active.resize(n_particles);
  active.fill_zero();
}

void WallContacts::restore(const WallContactsState& s, std::size_t n_particles) {
  if (s.active.size() != n_particles || s.history.size() != std::size_t(s.n_walls) * n_particles)
    throw std::invalid_argument("wall-contact state does not match the particle count");
  if (s.mesh_slots.size() != (meshes_ ? kMeshContactSlots * n_particles : 0))
    throw std::invalid_argument("mesh-contact state does not match the particle count and the case's meshes");
  mesh_slots.assign(s.mesh_slots);
  n_ = n_particles;
  n_walls_ = s.n_walls;
  history.assign(s.history);
  active.assign(s.active);
}

void WallContacts::grow(std::size_t n_new) {
  const std::size_t n_old = n_;
  active.append(std::vector<std::uint64_t>(n_new - n_old, 0));
  if (meshes_) mesh_slots.append(std::vector<MeshContactSlot>(kMeshContactSlots * (n_new - n_old)));
  n_ = n_new;
  if (n_walls_ == 0) return;
  DeviceArray<ContactHistory> grown(std::size_t(n_walls_) * n_new);
  const ContactHistory* src = history.data();
  ContactHistory* dst = grown.data();
  parallel_for(std::size_t(n_walls_) * n_new, [=] WINNOW_HD(std::size_t k) {
    const std::size_t w = k / n_new, i = k % n_new;
    dst[k] = i < n_old ? src[w * n_old + i] : ContactHistory{};
  });
  history.swap(grown);
}

void WallContacts::permute(const DeviceArray<int>& order, std::size_t n_keep) {
  permute_in_place(active, order.data());
  active.resize(n_keep);
  const std::size_t n_old = n_;
  n_ = n_keep;
  if (meshes_) permute_mesh_slots(order, n_keep);
  if (n_walls_ == 0) return;
  DeviceArray<ContactHistory> sorted(std::size_t(n_walls_) * n_keep);
  const ContactHistory* src = history.data();
  ContactHistory* dst = sorted.data();
  const int* o = order.data();
  parallel_for(std::size_t(n_walls_) * n_keep, [=] WINNOW_HD(std::size_t k) {
    const std::size_t w = k / n_keep, i = k % n_keep;
    dst[k] = src[w * n_old + std::size_t(o[i])];
  });
  history.swap(sorted);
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
