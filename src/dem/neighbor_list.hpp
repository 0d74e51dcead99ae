#pragma once
// Neighbour search on a hierarchy of grids (Ogarko & Luding 2012, "A fast
// multilevel algorithm for contact detection of arbitrarily polydisperse
// objects", Comput. Phys. Commun. 183, 931). Level l has cubic cells of side
// h_l, h_0 = smallest diameter + skin < h_1 < ... < largest diameter + skin,
// growing by a constant factor near 2 (1.7 to 2.8); levels no particle uses
// are dropped (a bimodal system keeps two, of exactly its two cutoffs), and a
// monodisperse system (or any spread of h below 2) has exactly one level, the
// uniform bins of before. Each particle lives in the finest level whose cell
// fits its own cutoff 2 r + skin. Each level's grid is laid and filled as
// dem/bin_grid.hpp lays every particle grid (the coupling's too).
//
// Particles are sorted by (level, Z-order (Morton) index of their cell in
// their level): each level's particles form one block, spatially ordered
// inside, so a row's partners come from at most one stream per level, and
// every particle of a finer level comes before every particle of a coarser
// one. A particle searches the 27 cells around it in its own level (pairs
// j > i, as before) and, in every coarser level, the cells that can hold a
// partner within r_i + r_j + skin (at most 27, mostly 8 to 12). Cross-level
// pairs are found only from the finer particle's side, which is the one
// with the lower index: so every pair of the half list still has j > i, and
// the row owner of a pair is the partner that comes first in the sorted order.
// A level's cells are looked up in dense arrays (one entry per cell, as the
// uniform bins were) while all dense levels together have at most
// max(8 n, 2^20) cells, coarsest first; a level beyond that (a fine level
// over a large domain) finds its occupied cells through a hash table built
// by sorting (no atomics), so it costs memory only for its particles.
//
// The half list holds every pair within r_i + r_j + skin exactly once and is
// rebuilt only when some particle has moved more than half the skin since the
// last build. Contact history moves to the new list by the pair's indices
// before the sort (the old partner array, held until the history is carried).
#include <cstdint>

#include "core/device_array.hpp"
#include "core/device_flag.hpp"
#include "core/vec3.hpp"
#include "dem/contact_law.hpp"
#include "dem/dem_state.hpp"
#include "dem/dem_state_view.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"
#include "dem/wall_contacts.hpp"

namespace winnow {

// The grid levels of one build (plain data, handed to kernels by value).
struct NeighborLevels {
  static constexpr int max_levels = 12;
  int count = 0;
  Vec3 origin;                  // shared by all levels: the particles' lower corner or the periodic box's lo face
  double cell[max_levels] = {};  // h_l: the largest cutoff 2 r + skin level l takes
  Vec3 width[max_levels];       // cell widths per axis, >= h_l (a periodic axis is tiled exactly)
  int dims[max_levels][3] = {};
  // Where level l's cells are found: >= 0, the offset of its row-major block
  // in the dense cell arrays; -1, through the hash table of occupied cells.
  std::int64_t dense_offset[max_levels] = {};
};

// One occupied cell: its key (level and Morton index) and its particles [begin, end).
struct NeighborCell {
  std::uint64_t key;
  int begin, end;
};

class NeighborList {
 public:
  // rebuild() throws std::invalid_argument if a periodic axis of `box` is
  // shorter than three cells of the coarsest level (largest diameter plus
  // skin; the 27-cell search would meet an image twice). `max_levels` caps
  // the number of grid levels: 0 chooses them from the sizes, 1 forces one
  // level of bins of the largest size (the search before levels existed).
  // `rolling_springs`: keep a rolling spring per pair (only the
  // elastic-plastic rolling model reads one: 24 bytes a pair, about 114 a
  // sphere in a packed bed, that other models need not hold).
  NeighborList(double skin, const PeriodicBox& box, int max_levels = 0, bool rolling_springs = true)
      : skin_(skin), box_(box), max_levels_(max_levels), rolling_springs_(rolling_springs) {}

  // True before the first build and once some particle's displacement
  // since the last build has exceeded skin/2.
  bool needs_rebuild(const Particles& p) const;

  // Sorts the particles by level and cell (permuting them and their wall
  // contacts), builds the list and carries the pair history over. Particles
  // flagged in `remove` (kernel memory, one byte per particle; `removed` of
  // them) are dropped on the way.
  void rebuild(Particles& p, WallContacts& walls, const std::uint8_t* remove = nullptr, std::size_t removed = 0);

  // Drops the particles flagged in `remove` (as rebuild() does) without a
  // new search: the others keep their order, their positions at the last
  // build and the list's pairs among them, with their springs. The list
  // stays exact (every pair within r_i + r_j + skin at the build is still
  // listed, and the rebuild test still measures from the build), so a step
  // with an outlet taking a sphere costs a compaction, not a build. Before
  // the first build it builds.
  void drop_particles(Particles& p, WallContacts& walls, const std::uint8_t* remove, std::size_t removed);

  // Lists the particles appended at the end, [n_old, p.size()), without a
  // new search of the others: each new sphere is tested against every
  // listed one at its position at the last build (pos_at_build) and the
  // other new ones where they are, the pairs within r_i + r_j + skin join
  // the row of the lower index, and the new spheres' positions become their
  // own build positions. The list stays exact in the sense the rebuild test
  // needs (every pair within the cutoff at the two spheres' build positions
  // is listed; the others cannot touch before one of them has moved half
  // the skin), springs and touching flags of listed pairs stay where they
  // were, and the particles keep their order (the newcomers at the end, off
  // the cell order until the next rebuild re-sorts them). A feed that adds
  // a few spheres every few steps so costs a pass over the particles and
  // one over the pairs, not a build. It builds instead when there is no
  // list yet, when more than kMaxAppended spheres come at once (the pass
  // costs n_old x their number), or when a newcomer is larger than the
  // coarsest level holds (the levels and the periodic-box check follow the
  // largest sphere).
  static constexpr std::size_t kMaxAppended = 32;
  void append_particles(Particles& p, WallContacts& walls, std::size_t n_old);

  // Copies the list as built (for checkpoints) and puts such a copy back;
  // the fields are dem/neighbor_list_fields.hpp's table.
  NeighborListState save() const;
  // The same, as views of the device arrays (DemSystem::state_view).
  void add_to(DemStateView& v) const;
  void restore(const NeighborListState& s, std::size_t n_particles);

  double skin() const { return skin_; }
  std::size_t pair_count() const { return partner.size(); }
  long rebuild_count() const { return rebuilds_; }
  long compaction_count() const { return compactions_; }
  long append_count() const { return appends_; }
  // Cell side of the coarsest level (largest diameter + skin).
  double bin_size() const { return levels_.count ? levels_.cell[levels_.count - 1] : 0.0; }
  // The levels of the last build (count 0 before the first).
  const NeighborLevels& levels() const { return levels_; }
  int level_count() const { return levels_.count; }
  // Wall-clock seconds spent in rebuild() so far (host timer; the end of
  // each rebuild waits for the device).
  double build_seconds() const { return build_seconds_; }

  // Half list in CSR form, row i = pairs (i, j) with j > i.
  DeviceArray<int> row_start;  // n + 1
  DeviceArray<int> partner;
  // Springs of each pair as seen from its row particle i; the rolling spring
  // is held (one per pair) only for the elastic-plastic rolling model,
  // otherwise it is empty.
  DeviceArray<Vec3> shear, rolling_spring;
  bool keeps_rolling_springs() const { return rolling_springs_; }
  // The same pairs seen from j: slots reverse_start[j] ... reverse_start[j+1]
  // belong to the pairs whose partner is j, in pair order, so each particle
  // sums its forces itself (no atomics, same result on any thread count).
  DeviceArray<int> reverse_start;  // n + 1
  // The pair at each reverse slot.
  DeviceArray<int> reverse_pair;
  // Written by the contact kernel each step: force and torque on partner j
  // of pair k, at k, so the kernel's stores run along its row; each
  // particle then gathers its contributions through reverse_pair (its own
  // row it sums directly). Stored at the reverse slots instead, the
  // scattered stores cost a fifth of the pair kernel (docs/performance.md,
  // 2026-12-24).
  // Not saved: rebuilt as zero (48 bytes a pair, a fifth of a packed bed's
  // memory, freed while the list is built). Force and torque interleaved in
  // one array made the per-particle pass slower, not faster
  // (docs/performance.md, 2026-12-24, the cyclone entry).
  DeviceArray<Vec3> force_on_j, torque_on_j;
  // 1 while the pair touches (a cohesive pair: while its contact holds),
  // carried over rebuilds with the springs; the force_on_j/torque_on_j
  // slots of other pairs are zero.
  DeviceArray<std::uint8_t> touching;
  // Positions at the last build, from which needs_rebuild() measures.
  DeviceArray<Vec3> pos_at_build;

  // Building blocks of rebuild(); public only because CUDA's extended
  // lambdas may not live in private member functions.
  void bin_and_sort(Particles& p, const std::uint8_t* remove, std::size_t n_keep);
  void plan_levels(const Particles& p, const std::uint8_t* remove, Vec3 lo, Vec3 hi, double r_min, double r_max);
  void build_cell_table(const Particles& p, std::size_t n_keep);
  void count_and_fill(Particles& p);
  // Throws std::runtime_error if `pairs` cannot be indexed or held in
  // `memory` bytes (default: this machine's), naming the skin.
  void check_pair_count(const Particles& p, std::int64_t pairs, double memory = 0.0) const;
  void carry_history(const DeviceArray<int>& old_row_start, const DeviceArray<int>& old_partner,
                     const DeviceArray<Vec3>& old_shear, const DeviceArray<Vec3>& old_rolling,
                     const DeviceArray<std::uint8_t>& old_touching, const Particles& p);
  void build_reverse(std::size_t n);
  void compact_rows(const DeviceArray<int>& order, const DeviceArray<int>& kept_before,
                    const std::uint8_t* remove, std::size_t n_keep, DeviceArray<int>& source);
  void compact_reverse(const DeviceArray<int>& order, const DeviceArray<int>& source, std::size_t n_keep);
  void append_rows(const Particles& p, std::size_t n_old, DeviceArray<int>& moved, DeviceArray<int>& appended);
  void append_reverse(std::size_t n, std::size_t n_old, const DeviceArray<int>& moved,
                      const DeviceArray<int>& appended);

 private:
  double skin_;
  PeriodicBox box_;
  int max_levels_;
  bool rolling_springs_;
  bool built_ = false;
  long rebuilds_ = 0, compactions_ = 0, appends_ = 0;
  double build_seconds_ = 0.0;
  NeighborLevels levels_;
  mutable DeviceFlag moved_;  // some particle moved past half the skin since the build
  DeviceFlag fill_mismatch_;  // the fill pass disagreed with the count pass (never, with exact_math)
  DeviceArray<std::uint64_t> keys_;  // (level, Morton index of the cell) of each particle, sorted
  DeviceArray<int> order_;
  // Dense levels: particles of cell c are [cell_start_[c], cell_end_[c]).
  DeviceArray<int> cell_start_, cell_end_;
  std::int64_t dense_cells_ = 0;
  bool any_hashed_ = false;
  // Occupied cells of the hashed levels, grouped by hash bucket: the cells
  // of bucket b are cells_[bucket_start_[b] .. bucket_start_[b + 1]).
  DeviceArray<NeighborCell> cells_;
  DeviceArray<int> bucket_start_;
  std::uint64_t bucket_mask_ = 0;
  DeviceArray<NeighborCell> cells_scratch_;
  DeviceArray<int> cell_index_, cell_bucket_, cell_perm_;
  DeviceArray<int> counts_;
  // The sort keys, order, cell tables and counts above serve one build
  // only: freed at its end (about 24 bytes a sphere between builds; the
  // allocators reuse the memory, core/device_memory's pool on a GPU).
  void release_build_scratch();
  void reset_shares(std::size_t m);  // m pairs' shares, zero
  // Puts new rows in place (compaction, append): the arguments get the old ones.
  void take_rows(DeviceArray<int>& rows, DeviceArray<int>& partners, DeviceArray<Vec3>& springs,
                 DeviceArray<Vec3>& rolling, DeviceArray<std::uint8_t>& touching_flags);
};

}  // namespace winnow
