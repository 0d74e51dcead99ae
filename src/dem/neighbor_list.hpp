#pragma once
// Neighbour search on uniform bins (side = largest diameter + skin).
// Particles are binned by a radix sort of their bin's Z-order (Morton)
// index, which also keeps spatial neighbours close in memory. The half list
// (j > i in sorted order) holds every pair within r_i + r_j + skin and is
// rebuilt only when some particle has moved more than half the skin since
// the last build. Contact history moves to the new list by partner id.
#include <cstdint>

#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_state.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"
#include "dem/wall_contacts.hpp"

namespace winnow {

class NeighborList {
 public:
  // rebuild() throws std::invalid_argument if a periodic axis of `box` is
  // shorter than three bins (the 27-bin search would meet an image twice).
  NeighborList(double skin, const PeriodicBox& box) : skin_(skin), box_(box) {}

  // True before the first build and once the largest displacement since the
  // last build exceeds skin/2.
  bool needs_rebuild(const Particles& p) const;

  // Sorts the particles by bin (permuting them and their wall contacts),
  // builds the list and carries the pair history over. Particles flagged in
  // `remove` (kernel memory, one byte per particle; `removed` of them) are
  // dropped on the way.
  void rebuild(Particles& p, WallContacts& walls, const std::uint8_t* remove = nullptr, std::size_t removed = 0);

  // Copies the list as built (for checkpoints) and puts such a copy back.
  NeighborListState save() const;
  void restore(const NeighborListState& s, std::size_t n_particles);

  double skin() const { return skin_; }
  std::size_t pair_count() const { return partner.size(); }
  long rebuild_count() const { return rebuilds_; }
  double bin_size() const { return bin_size_; }

  // Half list in CSR form, row i = pairs (i, j) with j > i.
  DeviceArray<int> row_start;  // n + 1
  DeviceArray<int> partner;
  DeviceArray<std::int64_t> partner_id;
  // Springs of each pair as seen from its row particle i; the rolling spring
  // is touched only by the elastic-plastic rolling model.
  DeviceArray<Vec3> shear, rolling_spring;
  // The same pairs seen from j: reverse_pair[reverse_start[j] ...] lists the
  // pairs whose partner is j, in a fixed order, so each particle sums its
  // forces itself (no atomics, same result on any thread count).
  DeviceArray<int> reverse_start;  // n + 1
  DeviceArray<int> reverse_pair;
  // Slot of pair k in the reverse order: reverse_pair[reverse_slot[k]] == k.
  DeviceArray<int> reverse_slot;
  // Written by the contact kernel each step: force and torque on partner j
  // of pair k, at the pair's reverse slot, so each particle then reads its
  // contributions from contiguous memory (its own row it sums directly).
  DeviceArray<Vec3> force_on_j, torque_on_j;
  // 1 while the pair touches; the force_on_j/torque_on_j slots of other
  // pairs are zero.
  DeviceArray<std::uint8_t> touching;

  // Building blocks of rebuild(); public only because CUDA's extended
  // lambdas may not live in private member functions.
  void bin_and_sort(Particles& p, const std::uint8_t* remove, std::size_t n_keep);
  void count_and_fill(Particles& p);
  void carry_history(const DeviceArray<int>& old_row_start, const DeviceArray<std::int64_t>& old_partner_id,
                     const DeviceArray<Vec3>& old_shear, const DeviceArray<Vec3>& old_rolling, const Particles& p);
  void build_reverse(std::size_t n);

 private:
  double skin_;
  PeriodicBox box_;
  bool built_ = false;
  long rebuilds_ = 0;
  double bin_size_ = 0.0;
  Vec3 bin_width_;
  Vec3 grid_origin_;
  int dims_[3] = {0, 0, 0};
  DeviceArray<Vec3> pos_at_build_;
  DeviceArray<std::uint32_t> keys_;  // Morton code of each particle's bin
  DeviceArray<std::uint32_t> cell_of_;
  DeviceArray<int> order_;
  DeviceArray<int> cell_start_, cell_end_;
  DeviceArray<int> counts_;
};

}  // namespace winnow
