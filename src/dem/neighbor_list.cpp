#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/device_flag.hpp"
#include "core/exact_math.hpp"
#include "core/machine_memory.hpp"
#include "core/parallel_for.hpp"
#include "core/permute.hpp"
#include "dem/bin_grid.hpp"
#include "dem/neighbor_list_fields.hpp"
#include "dem/unstable_state.hpp"

namespace winnow {

namespace {

// Squared displacement since the last build; a NaN position counts as
// infinitely far, so it forces a rebuild, which stops the run with a message.
struct Displacement2 {
  const Vec3* pos;
  const Vec3* ref;
  PeriodicBox box;
  WINNOW_HD double operator()(std::size_t i) const {
    const double d = norm2(box.minimum_image(pos[i] - ref[i]));
    return d == d ? d : INFINITY;
  }
};

// Cell keys: the level in the top four bits, the cell's Z-order (Morton)
// index in that level's grid below (20 bits per axis, interleaved x, y, z
// from the lowest bit). Axes with fewer cells leave their high bits zero,
// which orders cells exactly as interleaving only the bits each axis needs.
constexpr int kLevelShift = 60;
constexpr int kAxisCells = 1 << 20;
constexpr std::uint64_t kRemovedKey = ~std::uint64_t(0);  // sorts behind every cell (levels < 15)
static_assert(NeighborLevels::max_levels < 15, "the level must fit the key's top bits below the removal key");

// Spreads the low 21 bits of v to every third bit.
WINNOW_HD_INLINE std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1FFFFFull;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

WINNOW_HD_INLINE std::uint64_t cell_key(int level, int cx, int cy, int cz) {
  return (std::uint64_t(level) << kLevelShift) | spread_bits(std::uint64_t(cx)) |
         (spread_bits(std::uint64_t(cy)) << 1) | (spread_bits(std::uint64_t(cz)) << 2);
}

// Bucket of a cell key (the 64-bit finaliser of MurmurHash3).
WINNOW_HD_INLINE std::uint64_t hash_key(std::uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  k *= 0xc4ceb9fe1a85ec53ull;
  k ^= k >> 33;
  return k;
}

// The finest level whose cell fits a cutoff 2 r + skin (the coarsest takes the rest).
WINNOW_HD_INLINE int level_of(const NeighborLevels& lv, double cut) {
  int l = 0;
  while (l + 1 < lv.count && lv.cell[l] < cut) ++l;
  return l;
}

// Cell of position x in level l, clamped into the grid (dem/bin_grid.hpp).
WINNOW_HD_INLINE void cell_in(const NeighborLevels& lv, int l, Vec3 x, int c[3]) {
  const Vec3 o = lv.origin, w = lv.width[l];
  const int* n = lv.dims[l];
  c[0] = bin_on_axis(x.x, o.x, w.x, n[0]);
  c[1] = bin_on_axis(x.y, o.y, w.y, n[1]);
  c[2] = bin_on_axis(x.z, o.z, w.z, n[2]);
}

// Bin index c along an axis of n bins, wrapped if periodic; -1 if outside.
WINNOW_HD_INLINE int wrap_bin(int c, int n, bool periodic) {
  if (c >= 0 && c < n) return c;
  if (!periodic) return -1;
  return c < 0 ? c + n : c - n;
}

struct LevelMask {
  const double* radius;
  const std::uint8_t* remove;
  NeighborLevels levels;
  double skin;
  WINNOW_HD std::uint32_t operator()(std::size_t i) const {
    if (remove && remove[i]) return 0u;
    return 1u << level_of(levels, 2.0 * radius[i] + skin);
  }
};

struct OrOp {
  WINNOW_HD std::uint32_t operator()(std::uint32_t a, std::uint32_t b) const { return a | b; }
};

// Occupied cells. A dense level indexes arrays by row-major cell number; a
// hashed level looks the cell's key up in a table whose buckets are ranges
// of a list sorted by bucket (built by a stable sort, so it is the same on
// any thread count; a lookup's answer does not depend on the layout anyway).
// Each returns the particles [begin, end) of cell (x, y, z), false if none.
struct DenseCells {
  const int* start;
  const int* end;
  std::int64_t offset;
  int nx, ny;
  WINNOW_HD_INLINE bool operator()(int x, int y, int z, int& b, int& e) const {
    const std::int64_t c = offset + (std::int64_t(z) * ny + y) * nx + x;
    b = start[c];
    e = end[c];
    return e > b;
  }
};

struct HashedCells {
  const NeighborCell* cells;
  const int* bucket_start;
  std::uint64_t mask;
  int level;
  WINNOW_HD_INLINE bool operator()(int x, int y, int z, int& b, int& e) const {
    const std::uint64_t key = cell_key(level, x, y, z);
    const std::uint64_t bucket = hash_key(key) & mask;
    const int last = bucket_start[bucket + 1];
    for (int q = bucket_start[bucket]; q < last; ++q)
      if (cells[q].key == key) {
        b = cells[q].begin;
        e = cells[q].end;
        return true;
      }
    return false;
  }
};

// Visits, once, every particle j that forms a half-list pair with particle i
// (within the neighbour cutoff r_i + r_j + skin): j > i in i's own level,
// every j in the coarser levels (whose indices are all above i's).
struct LevelGrid {
  const Vec3* pos;
  const double* radius;
  const std::uint64_t* key;  // sorted cell key of each particle: its level is the top bits
  const int* cell_start;     // dense levels
  const int* cell_end;
  const NeighborCell* cells;  // hashed levels
  const int* bucket_start;
  std::uint64_t mask;
  NeighborLevels lv;
  double skin;
  PeriodicBox box;  // periodic axes: neighbour cells wrap, distances to the nearest image

  // Particles j >= first of one cell within the cutoff of i (the nearest
  // image's distance; without periodic axes that is the plain difference).
  // Rounding-exact (core/exact_math.hpp): the count and the fill pass, and
  // every back end, decide each borderline pair the same way.
  template <bool Periodic, class Visit>
  WINNOW_HD_INLINE void scan(int first, int end, Vec3 xi, double ri, Visit& visit) const {
    for (int j = first; j < end; ++j) {
      const double cut = ri + radius[j] + skin;
      const Vec3 d = Periodic ? box.minimum_image(xi - pos[j]) : xi - pos[j];
      if (exact_norm2(d) < exact_mul(cut, cut)) visit(j);
    }
  }

  // Own level: the 27 cells around i's cell c, partners after i (each pair once).
  template <bool Periodic, class Cells, class Visit>
  WINNOW_HD_INLINE void own_level(const Cells& find, int i, const int c[3], const int n[3], Vec3 xi, double ri,
                                  Visit& visit) const {
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = wrap_bin(c[2] + dz, n[2], box.periodic[2]);
      if (z < 0) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = wrap_bin(c[1] + dy, n[1], box.periodic[1]);
        if (y < 0) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = wrap_bin(c[0] + dx, n[0], box.periodic[0]);
          if (x < 0) continue;
          int begin, end;
          if (!find(x, y, z, begin, end) || end <= i + 1) continue;
          scan<Periodic>(begin > i + 1 ? begin : i + 1, end, xi, ri, visit);
        }
      }
    }
  }

  // A coarser level: all partners in the cells [lo, hi] (wrapped on periodic axes).
  template <bool Periodic, class Cells, class Visit>
  WINNOW_HD_INLINE void coarser_level(const Cells& find, const int lo[3], const int hi[3], const int n[3], Vec3 xi,
                                      double ri, Visit& visit) const {
    for (int zz = lo[2]; zz <= hi[2]; ++zz) {
      const int z = wrap_bin(zz, n[2], true);
      for (int yy = lo[1]; yy <= hi[1]; ++yy) {
        const int y = wrap_bin(yy, n[1], true);
        for (int xx = lo[0]; xx <= hi[0]; ++xx) {
          const int x = wrap_bin(xx, n[0], true);
          int begin, end;
          if (find(x, y, z, begin, end)) scan<Periodic>(begin, end, xi, ri, visit);
        }
      }
    }
  }

  WINNOW_HD_INLINE DenseCells dense(int l) const {
    return {cell_start, cell_end, lv.dense_offset[l], lv.dims[l][0], lv.dims[l][1]};
  }
  WINNOW_HD_INLINE HashedCells hashed(int l) const { return {cells, bucket_start, mask, l}; }

  template <class Visit>
  WINNOW_HD_INLINE void for_each_neighbor(int i, Visit&& visit) const {
    if (box.any())
      neighbors_of<true>(i, visit);
    else
      neighbors_of<false>(i, visit);
  }

  template <bool Periodic, class Visit>
  WINNOW_HD_INLINE void neighbors_of(int i, Visit& visit) const {
    const Vec3 xi = pos[i];
    const double ri = radius[i];
    const int a = int(key[i] >> kLevelShift);
    int c[3];
    cell_in(lv, a, xi, c);
    if (lv.dense_offset[a] >= 0)
      own_level<Periodic>(dense(a), i, c, lv.dims[a], xi, ri, visit);
    else
      own_level<Periodic>(hashed(a), i, c, lv.dims[a], xi, ri, visit);
    // Coarser levels: partners j there have 2 r_j + skin <= h_b, so they lie
    // within w = r_i + (h_b + skin) / 2 (< h_b) of i along each axis; that box
    // spans at most 3 cells per axis, mostly 2. A small margin covers rounding.
    const double xs[3] = {xi.x, xi.y, xi.z}, os[3] = {lv.origin.x, lv.origin.y, lv.origin.z};
    for (int b = a + 1; b < lv.count; ++b) {
      const double w = exact_mul(exact_add(ri, exact_mul(0.5, lv.cell[b] + skin)), 1.0 + 1e-9);
      const double ws[3] = {lv.width[b].x, lv.width[b].y, lv.width[b].z};
      const int* nb = lv.dims[b];
      int lo[3], hi[3];
      bool none = false;
      for (int d = 0; d < 3; ++d) {
        lo[d] = int(floor((xs[d] - w - os[d]) / ws[d]));
        hi[d] = int(floor((xs[d] + w - os[d]) / ws[d]));
        if (box.periodic[d]) {
          if (hi[d] - lo[d] + 1 > nb[d]) {  // cannot happen (w < h_b, >= 3 cells); never visit a cell twice
            lo[d] = 0;
            hi[d] = nb[d] - 1;
          }
        } else {
          lo[d] = lo[d] > 0 ? lo[d] : 0;
          hi[d] = hi[d] < nb[d] - 1 ? hi[d] : nb[d] - 1;
          none = none || lo[d] > hi[d];
        }
      }
      if (none) continue;
      if (lv.dense_offset[b] >= 0)
        coarser_level<Periodic>(dense(b), lo, hi, nb, xi, ri, visit);
      else
        coarser_level<Periodic>(hashed(b), lo, hi, nb, xi, ri, visit);
    }
  }
};

// The pairs the spheres appended at [n_old, n) form (append_particles): an
// old sphere i, at its position at the last build, with every newcomer; a
// newcomer with the newcomers after it. The same rounding-exact test as
// LevelGrid::scan, row particle first.
struct AppendedPairs {
  const Vec3* at_build;  // the old spheres' positions at the last build
  const Vec3* pos;
  const double* radius;
  int n_old, n;
  double skin;
  PeriodicBox box;
  template <class Visit>
  WINNOW_HD_INLINE void of(int i, Visit&& visit) const {
    const Vec3 xi = i < n_old ? at_build[i] : pos[i];
    const double ri = radius[i];
    for (int j = i < n_old ? n_old : i + 1; j < n; ++j) {
      const double cut = ri + radius[j] + skin;
      const Vec3 d = box.minimum_image(xi - pos[j]);
      if (exact_norm2(d) < exact_mul(cut, cut)) visit(j);
    }
  }
};

}  // namespace

bool NeighborList::needs_rebuild(const Particles& p) const {
  if (!built_ || pos_at_build.size() != p.size()) return true;
  if (p.size() == 0) return false;
  // A flag raised by any particle past half the skin (sticky until the
  // next build), read with one 4-byte copy: no reduction per step.
  const Displacement2 d2{p.pos.data(), pos_at_build.data(), box_};
  const double limit = 0.25 * skin_ * skin_;
  int* moved = moved_.data();
  parallel_for(p.size(), [=] WINNOW_HD(std::size_t i) {
    if (d2(i) > limit) raise_flag(moved);
  });
  return moved_.raised();
}

void NeighborList::bin_and_sort(Particles& p, const std::uint8_t* remove, std::size_t n_keep) {
  const std::size_t n = p.size();
  const ParticleExtent b = transform_reduce_index(
      n, ParticleExtentOf{p.pos.data(), p.radius.data(), remove, box_, false}, ParticleExtent::empty(),
      ParticleExtentOp{});
  if (!b.finite())
    throw UnstableStateError("a particle position is not finite (NaN or infinity): the simulation has "
                               "become unstable");
  plan_levels(p, remove, b.lo, b.hi, b.min_radius, b.max_radius);

  keys_.resize(n);
  order_.resize(n);
  std::uint64_t* keys = keys_.data();
  int* order = order_.data();
  const Vec3* pos = p.pos.data();
  const double* radius = p.radius.data();
  const NeighborLevels lv = levels_;
  const double skin = skin_;
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const int l = level_of(lv, 2.0 * radius[i] + skin);
    int c[3];
    cell_in(lv, l, pos[i], c);
    // Particles to remove sort behind all others.
    keys[i] = remove && remove[i] ? kRemovedKey : cell_key(l, c[0], c[1], c[2]);
    order[i] = int(i);
  });
  stable_sort_by_key(keys, order, n);
  p.permute(order_);
  p.truncate(n_keep);
  build_cell_table(p, n_keep);
}

void NeighborList::plan_levels(const Particles& p, const std::uint8_t* remove, Vec3 lo, Vec3 hi, double r_min,
                               double r_max) {
  // Candidate levels h_0 = 2 r_min + skin < ... < 2 r_max + skin, spaced by
  // a constant factor as close to 2 as the count allows (1.7 to 2.8): below a
  // spread of 2 in h a single level of the largest size, as for one size.
  const double h_lo = 2.0 * r_min + skin_, h_hi = 2.0 * r_max + skin_;
  const int cap = max_levels_ > 0 && max_levels_ < NeighborLevels::max_levels ? max_levels_ : NeighborLevels::max_levels;
  int count = 1;
  if (h_hi >= 2.0 * h_lo) count = 1 + int(std::lround(std::log2(h_hi / h_lo)));
  count = count < cap ? count : cap;
  NeighborLevels lv;
  lv.count = count;
  for (int l = 0; l < count; ++l)
    lv.cell[l] = l + 1 == count ? h_hi : h_lo * std::pow(h_hi / h_lo, double(l) / double(count - 1));
  if (count > 1) {  // drop the levels nobody lives in (a bimodal system keeps two)
    const std::uint32_t used =
        transform_reduce_index(p.size(), LevelMask{p.radius.data(), remove, lv, skin_}, 0u, OrOp{});
    int kept = 0;
    for (int l = 0; l < count; ++l)
      if (used & (1u << l)) lv.cell[kept++] = lv.cell[l];
    lv.count = kept > 0 ? kept : 1;
  }
  // Grids (dem/bin_grid.hpp): a periodic axis tiled exactly by whole cells
  // from the box's lo face; an open axis from the particles' lower corner,
  // with cells widened only where 2^20 of them would not span the particles.
  const double box_lo[3] = {box_.lo.x, box_.lo.y, box_.lo.z}, box_hi[3] = {box_.hi.x, box_.hi.y, box_.hi.z};
  const double part_lo[3] = {lo.x, lo.y, lo.z}, part_hi[3] = {hi.x, hi.y, hi.z};
  double origin[3] = {0.0, 0.0, 0.0};
  for (int l = 0; l < lv.count; ++l) {
    const double h = lv.cell[l];
    double width[3];
    for (int d = 0; d < 3; ++d) {
      const AxisBins a = tile_axis(box_.periodic[d], box_lo[d], box_hi[d], part_lo[d], part_hi[d], h, kAxisCells);
      if (box_.periodic[d] && a.count < 3)
        throw std::invalid_argument(fmt::format(
            "the periodic {} axis is {:.4g} m long, less than three neighbour bins of {:.4g} m (largest diameter "
            "plus skin): make the periodic box longer or the skin smaller",
            "xyz"[d], box_hi[d] - box_lo[d], h));
      lv.dims[l][d] = a.count;
      width[d] = a.width;
      origin[d] = a.origin;
    }
    lv.width[l] = {width[0], width[1], width[2]};
  }
  lv.origin = {origin[0], origin[1], origin[2]};
  // Dense cell arrays for the coarsest levels while they fit the budget.
  const double budget = std::fmax(8.0 * double(p.size()), double(1 << 20));
  double used_cells = 0.0;
  dense_cells_ = 0;
  any_hashed_ = false;
  for (int l = lv.count - 1; l >= 0; --l) {
    const double cells = double(lv.dims[l][0]) * double(lv.dims[l][1]) * double(lv.dims[l][2]);
    if (used_cells + cells <= budget) {
      lv.dense_offset[l] = dense_cells_;
      dense_cells_ += std::int64_t(cells);
      used_cells += cells;
    } else {
      lv.dense_offset[l] = -1;
      any_hashed_ = true;
    }
  }
  levels_ = lv;
}

void NeighborList::build_cell_table(const Particles& p, std::size_t n_keep) {
  // Each cell's particles are contiguous in the sorted order. Dense levels
  // record where, by cell number; hashed levels' runs are listed.
  const std::uint64_t* keys = keys_.data();
  const Vec3* pos = p.pos.data();
  const NeighborLevels lv = levels_;
  cell_start_.resize(std::size_t(dense_cells_));
  cell_end_.resize(std::size_t(dense_cells_));
  cell_start_.fill_zero();
  cell_end_.fill_zero();
  counts_.resize(n_keep);
  int* head = counts_.data();
  int* start = cell_start_.data();
  int* end = cell_end_.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
    const bool first = k == 0 || keys[k] != keys[k - 1], last = k + 1 == n_keep || keys[k + 1] != keys[k];
    const int l = int(keys[k] >> kLevelShift);
    head[k] = 0;
    if (lv.dense_offset[l] < 0) {
      head[k] = first;
      return;
    }
    int c[3];
    cell_in(lv, l, pos[k], c);
    const std::int64_t q =
        lv.dense_offset[l] + (std::int64_t(c[2]) * lv.dims[l][1] + c[1]) * std::int64_t(lv.dims[l][0]) + c[0];
    if (first) start[q] = int(k);
    if (last) end[q] = int(k + 1);
  });
  int n_cells = 0;
  if (any_hashed_) {
    cell_index_.resize(n_keep);
    int* index = cell_index_.data();
    n_cells = exclusive_scan(head, index, n_keep);
    cells_.resize(std::size_t(n_cells));
    NeighborCell* cells = cells_.data();
    parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
      if (lv.dense_offset[keys[k] >> kLevelShift] >= 0) return;
      const int c = index[k] + head[k] - 1;  // index[k] counts the hashed runs that start before k
      if (head[k]) {
        cells[c].key = keys[k];
        cells[c].begin = int(k);
      }
      if (k + 1 == n_keep || keys[k + 1] != keys[k]) cells[c].end = int(k + 1);
    });
  }
  cells_.resize(std::size_t(n_cells));
  // Group the hashed cells by bucket (two to four buckets per cell).
  std::size_t buckets = 1;
  while (buckets < 2 * std::size_t(n_cells) && buckets < (std::size_t(1) << 30)) buckets *= 2;
  bucket_mask_ = std::uint64_t(buckets - 1);
  bucket_start_.resize(buckets + 1);
  if (n_cells == 0) {
    bucket_start_.fill_zero();
    return;
  }
  cell_bucket_.resize(std::size_t(n_cells));
  cell_perm_.resize(std::size_t(n_cells));
  int* bucket = cell_bucket_.data();
  int* perm = cell_perm_.data();
  const NeighborCell* cells = cells_.data();
  const std::uint64_t mask = bucket_mask_;
  parallel_for(std::size_t(n_cells), [=] WINNOW_HD(std::size_t c) {
    bucket[c] = int(hash_key(cells[c].key) & mask);
    perm[c] = int(c);
  });
  stable_sort_by_key(bucket, perm, std::size_t(n_cells));
  permute_in_place(cells_, perm, cells_scratch_);
  lower_bound_of_each(bucket, std::size_t(n_cells), int(buckets + 1), bucket_start_.data());
}

// Before the list is allocated: its rows are int-indexed, and each pair
// costs at most about 106 bytes (with rolling springs): while the history
// is carried, the new and the old partner, springs and touching flags (2 ×
// 53); once built, partner, springs, touching, reverse slot and the force
// and torque on j (105). A skin far larger than the particles lists nearly
// every pair; say so rather than overflow or run out of memory.
void NeighborList::check_pair_count(const Particles& p, std::int64_t pairs, double memory) const {
  constexpr double bytes_per_pair = 106.0;
  const double per_particle = double(pairs) / double(std::max<std::size_t>(p.size(), 1));
  const std::string cause = fmt::format(
      "the skin ({:.4g} m) is large against the particles (the finest level's cells are {:.4g} m): a skin of a "
      "fraction of the diameter is usual ([neighbor] skin, docs/case-file.md)",
      skin_, levels_.count ? levels_.cell[0] : 0.0);
  if (pairs > std::int64_t(std::numeric_limits<int>::max()))
    throw std::runtime_error(fmt::format("the neighbour list would hold {} pairs ({:.0f} per particle), more than "
                                         "the {} a list can index; {}",
                                         pairs, per_particle, std::numeric_limits<int>::max(), cause));
  const std::string shortfall =
      memory_shortfall(double(pairs) * bytes_per_pair, fmt::format("{} pairs, {:.0f} per particle, with their "
                                                                   "contact history",
                                                                   pairs, per_particle),
                        memory);
  if (!shortfall.empty())
    throw std::runtime_error(fmt::format("the neighbour list {}; {}", shortfall, cause));
}

void NeighborList::count_and_fill(Particles& p) {
  const std::size_t n = p.size();
  const LevelGrid grid{p.pos.data(),       p.radius.data(),      keys_.data(), cell_start_.data(),
                       cell_end_.data(),    cells_.data(),        bucket_start_.data(), bucket_mask_,
                       levels_,             skin_,                box_};
  counts_.resize(n + 1);
  int* counts = counts_.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int c = 0;
    grid.for_each_neighbor(int(i), [&](int) { ++c; });
    counts[i] = c;
  });
  counts_.resize(n);
  check_pair_count(p, transform_reduce_index(
                          n, [=] WINNOW_HD(std::size_t i) { return std::int64_t(counts[i]); }, std::int64_t(0),
                          [] WINNOW_HD(std::int64_t a, std::int64_t b) { return a + b; }));
  row_start.resize(n + 1);
  const int total = exclusive_scan(counts_.data(), row_start.data(), n);
  copy_host_to_device(row_start.data() + n, &total, sizeof(int));

  partner.resize(std::size_t(total));
  int* part = partner.data();
  const int* rows = row_start.data();
  int* disagree = fill_mismatch_.data();
  // Each fill stays inside its row, and a row the fill does not fill
  // exactly is reported: the passes share their arithmetic (exact_math), so
  // this would mean a back end rounds the same expression two ways.
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int k = rows[i];
    const int end = rows[i + 1];
    grid.for_each_neighbor(int(i), [&](int j) {
      if (k < end) part[k] = j;
      ++k;
    });
    if (k != end) raise_flag(disagree);
  });
  if (fill_mismatch_.raised())
    throw std::logic_error("neighbour list: the count and fill passes found different pairs (a back end rounded "
                           "the same distance test two ways); please report this with the case");
}

void NeighborList::carry_history(const DeviceArray<int>& old_row_start, const DeviceArray<int>& old_partner,
                                 const DeviceArray<Vec3>& old_shear, const DeviceArray<Vec3>& old_rolling,
                                 const DeviceArray<std::uint8_t>& old_touching, const Particles& p) {
  shear.resize(partner.size());
  touching.resize(partner.size());
  rolling_spring.resize(rolling_springs_ ? partner.size() : 0);
  if (partner.empty()) return;
  Vec3* sh = shear.data();
  Vec3* rs = rolling_springs_ ? rolling_spring.data() : nullptr;
  const int* rows = row_start.data();
  const int* part = partner.data();
  const int* order = order_.data();  // new index -> old index
  const int old_n = old_row_start.empty() ? 0 : int(old_row_start.size()) - 1;
  const int* old_rows = old_row_start.data();
  const int* old_part = old_partner.data();  // old indices
  const Vec3* old_sh = old_shear.data();
  std::uint8_t* tc = touching.data();
  const std::uint8_t* old_tc = old_touching.size() == old_partner.size() ? old_touching.data() : nullptr;
  // The old list has rolling springs only if this one keeps them (and it
  // was built); a list restored without them starts them at zero.
  const Vec3* old_rs = old_rolling.size() == old_partner.size() ? old_rolling.data() : nullptr;
  parallel_for(p.size(), [=] WINNOW_HD(std::size_t i) {
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      Vec3 s{}, r{};
      std::uint8_t t = 0;  // a pair new to the list was apart (touching pairs are always listed)
      const int j = part[k];
      const int oi = order[i], oj = order[j];
      if (oi < old_n && oj < old_n) {
        // The old list stored the pair in the row of whichever came first
        // (also across levels: a finer level sorts before a coarser one).
        const int row = oi < oj ? oi : oj;
        const int want = oi < oj ? oj : oi;
        for (int q = old_rows[row]; q < old_rows[row + 1]; ++q)
          if (old_part[q] == want) {
            // Springs are stored as seen from the row's particle; a pair
            // whose order flipped (the two re-sorted past each other, or a
            // change of levels after insertion or removal) sees them reversed.
            const double sign = row == oi ? 1.0 : -1.0;
            s = sign * old_sh[q];
            if (old_rs) r = sign * old_rs[q];
            t = old_tc ? old_tc[q] : 1;
            break;
          }
      }
      sh[k] = s;
      if (rs) rs[k] = r;
      tc[k] = t;
    }
  });
}

void NeighborList::build_reverse(std::size_t n) {
  const std::size_t m = partner.size();
  DeviceArray<int> keys(partner);
  reverse_pair.resize(m);
  int* rp = reverse_pair.data();
  parallel_for(m, [=] WINNOW_HD(std::size_t k) { rp[k] = int(k); });
  stable_sort_by_key(keys.data(), rp, m);  // grouped by partner, in pair order within a group
  reverse_start.resize(n + 1);
  lower_bound_of_each(keys.data(), m, int(n + 1), reverse_start.data());
}

void NeighborList::rebuild(Particles& p, WallContacts& walls, const std::uint8_t* remove, std::size_t removed) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = p.size();
  if (removed > n) throw std::invalid_argument("asked to remove more particles than there are");
  if (n > std::size_t(2147483647)) throw std::runtime_error("more than 2^31 particles are not supported");
  DeviceArray<int> old_row_start, old_partner;
  DeviceArray<Vec3> old_shear, old_rolling;
  DeviceArray<std::uint8_t> old_touching;
  if (built_) {  // rows indexed by the current (pre-sort) order; appended particles have none
    old_row_start.swap(row_start);
    old_partner.swap(partner);
    old_shear.swap(shear);
    old_rolling.swap(rolling_spring);
    old_touching.swap(touching);
  }
  // What the new list rebuilds from scratch goes now, so the old list's
  // history and the new list never coexist with it (the build's peak).
  force_on_j.release();
  torque_on_j.release();
  reverse_pair.release();
  const std::size_t n_keep = n - removed;
  if (n_keep == 0) {
    levels_ = NeighborLevels{};
    p.truncate(0);
    walls.clear();
    row_start.resize(1);
    row_start.fill_zero();
    reverse_start = row_start;
    partner.resize(0);
    shear.resize(0);
    rolling_spring.resize(0);
    reverse_pair.resize(0);
  } else {
    bin_and_sort(p, remove, n_keep);
    walls.permute(order_, n_keep, p, skin_, true);
    count_and_fill(p);
    carry_history(old_row_start, old_partner, old_shear, old_rolling, old_touching, p);
    old_partner.release();
    old_shear.release();
    old_rolling.release();
    old_touching.release();
    build_reverse(n_keep);
  }
  release_build_scratch();  // before the partners' slots: not both at the build's peak
  const std::size_t m = partner.size();
  // The touching flags came over with the springs (a cohesive contact holds
  // at a gap only if it touched); the partners' slots start at zero, so a
  // pair the next force pass finds apart, and leaves alone, adds nothing.
  touching.resize(m);
  reset_shares(m);
  pos_at_build = p.pos;
  moved_.clear();
  built_ = true;
  ++rebuilds_;
  device_synchronize("neighbour-list rebuild");
  build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void NeighborList::drop_particles(Particles& p, WallContacts& walls, const std::uint8_t* remove,
                                  std::size_t removed) {
  const std::size_t n = p.size();
  if (!built_ || pos_at_build.size() != n || row_start.size() != n + 1) return rebuild(p, walls, remove, removed);
  if (removed == 0) return;
  if (removed > n) throw std::invalid_argument("asked to remove more particles than there are");
  const std::size_t n_keep = n - removed;
  // kept_before[i]: kept particles before i. The kept ones keep their order
  // (new index kept_before[i]); the removed ones go behind, to be truncated.
  DeviceArray<int> keep(n), kept_before(n), order(n);
  int* kp = keep.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) { kp[i] = remove[i] ? 0 : 1; });
  exclusive_scan(keep.data(), kept_before.data(), n);
  const int* before = kept_before.data();
  int* o = order.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    o[remove[i] ? n_keep + (i - std::size_t(before[i])) : std::size_t(before[i])] = int(i);
  });
  DeviceArray<int> source_pair;
  compact_rows(order, kept_before, remove, n_keep, source_pair);
  compact_reverse(order, source_pair, n_keep);
  DeviceArray<Vec3> scratch;
  permute_in_place(pos_at_build, order.data(), scratch);
  pos_at_build.resize(n_keep);
  p.permute(order);
  p.truncate(n_keep);
  walls.permute(order, n_keep, p, skin_, false);
  const std::size_t m = partner.size();
  reset_shares(m);
  ++compactions_;
  device_synchronize("neighbour-list compaction");
}

// The rows of the kept particles, in their new order, without the pairs
// whose partner goes; partners renumbered, springs and touching flags along;
// source[q] = the old index of new pair q.
void NeighborList::compact_rows(const DeviceArray<int>& order, const DeviceArray<int>& kept_before,
                                const std::uint8_t* remove, std::size_t n_keep, DeviceArray<int>& source) {
  const int* o = order.data();
  const int* before = kept_before.data();
  const int* old_rows = row_start.data();
  const int* old_part = partner.data();
  DeviceArray<int> counts(n_keep + 1), rows(n_keep + 1);
  int* cnt = counts.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t a) {
    const int i = o[a];
    int c = 0;
    for (int k = old_rows[i]; k < old_rows[i + 1]; ++k) c += remove[old_part[k]] ? 0 : 1;
    cnt[a] = c;
  });
  const int total = exclusive_scan(counts.data(), rows.data(), n_keep);
  copy_host_to_device(rows.data() + n_keep, &total, sizeof(int));
  const std::size_t m = std::size_t(total);
  DeviceArray<int> new_partner(m);
  DeviceArray<Vec3> new_shear(m), new_rolling(rolling_spring.empty() ? 0 : m);
  DeviceArray<std::uint8_t> new_touching(m);
  int* np = new_partner.data();
  Vec3* ns = new_shear.data();
  Vec3* nr = rolling_spring.empty() ? nullptr : new_rolling.data();
  std::uint8_t* nt = new_touching.data();
  source.resize(m);
  int* src = source.data();
  const Vec3* os = shear.data();
  const Vec3* orl = rolling_spring.empty() ? nullptr : rolling_spring.data();
  const std::uint8_t* ot = touching.data();
  const int* nrow = rows.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t a) {
    const int i = o[a];
    int q = nrow[a];
    for (int k = old_rows[i]; k < old_rows[i + 1]; ++k) {
      const int j = old_part[k];
      if (remove[j]) continue;
      np[q] = before[j];
      src[q] = k;
      ns[q] = os[k];
      if (nr) nr[q] = orl[k];
      nt[q] = ot[k];
      ++q;
    }
  });
  take_rows(rows, new_partner, new_shear, new_rolling, new_touching);
}

// The reverse order (pairs grouped by partner, in pair order) of the
// compacted list without a sort: partners and pairs were renumbered in
// their old order, so the new reverse order is the old one with the
// dropped pairs left out. A kept slot's new number is the count of kept
// slots before it; a kept particle's reverse rows start at the count of
// kept slots before its old start.
void NeighborList::compact_reverse(const DeviceArray<int>& order, const DeviceArray<int>& source, std::size_t n_keep) {
  const std::size_t m_old = reverse_pair.size(), m = source.size();
  DeviceArray<int> new_pair_of(m_old);  // an old pair's new index, or -1: dropped
  int* npo = new_pair_of.data();
  const int* src = source.data();
  parallel_for(m_old, [=] WINNOW_HD(std::size_t k) { npo[k] = -1; });
  parallel_for(m, [=] WINNOW_HD(std::size_t k) { npo[src[k]] = int(k); });
  DeviceArray<int> kept_slot(m_old + 1), slots_before(m_old + 1);
  int* ks = kept_slot.data();
  const int* old_pair = reverse_pair.data();
  parallel_for(m_old + 1, [=] WINNOW_HD(std::size_t q) { ks[q] = q < m_old && npo[old_pair[q]] >= 0 ? 1 : 0; });
  exclusive_scan(kept_slot.data(), slots_before.data(), m_old + 1);  // entry m_old: all kept slots
  const int* before = slots_before.data();
  DeviceArray<int> new_pair(m), new_start(n_keep + 1);
  int* np = new_pair.data();
  parallel_for(m_old, [=] WINNOW_HD(std::size_t q) {
    if (ks[q]) np[before[q]] = npo[old_pair[q]];
  });
  int* start = new_start.data();
  const int* o = order.data();
  const int* old_start = reverse_start.data();
  parallel_for(n_keep + 1, [=] WINNOW_HD(std::size_t a) {
    start[a] = a < n_keep ? before[old_start[o[a]]] : before[m_old];
  });
  reverse_pair.swap(new_pair);
  reverse_start.swap(new_start);
}

void NeighborList::append_particles(Particles& p, WallContacts& walls, std::size_t n_old) {
  const std::size_t n = p.size();
  if (n < n_old) throw std::invalid_argument("append_particles: fewer particles than before the append");
  const bool listed = built_ && n_old > 0 && pos_at_build.size() == n_old && row_start.size() == n_old + 1;
  if (listed && n == n_old) return;
  const std::size_t added = n - n_old;
  if (!listed || added > kMaxAppended) return rebuild(p, walls);
  const double* radius = p.radius.data() + n_old;
  const double r_new = transform_reduce_index(
      added, [=] WINNOW_HD(std::size_t k) { return radius[k]; }, 0.0, MaxOp{});
  if (2.0 * r_new + skin_ > bin_size()) return rebuild(p, walls);
  const auto t0 = std::chrono::steady_clock::now();
  force_on_j.release();  // rebuilt as zero below, as after a build
  torque_on_j.release();
  DeviceArray<int> moved, appended;
  append_rows(p, n_old, moved, appended);
  append_reverse(n, n_old, moved, appended);
  const std::size_t m = partner.size();
  reset_shares(m);
  // The newcomers' build positions are where they are; geometric growth,
  // as the particles' own arrays grow (DeviceArray::append).
  if (n > pos_at_build.capacity()) pos_at_build.reserve(std::max(n, pos_at_build.capacity() * 3 / 2));
  pos_at_build.resize(n);
  copy_device_to_device(pos_at_build.data() + n_old, p.pos.data() + n_old, added * sizeof(Vec3));
  walls.list_appended(p, n_old, skin_);  // their nearby triangles, from the same positions
  ++appends_;
  device_synchronize("neighbour-list append");
  build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The rows with the newcomers' pairs: an old row keeps its pairs (partner,
// springs, touching flag) and gains its pairs with newcomers at its end; a
// newcomer's row holds its pairs with later newcomers. moved[k]: the new
// index of old pair k; appended[i]: the pairs row i gained (at its end).
void NeighborList::append_rows(const Particles& p, std::size_t n_old, DeviceArray<int>& moved,
                               DeviceArray<int>& appended) {
  const std::size_t n = p.size();
  const AppendedPairs pairs{pos_at_build.data(), p.pos.data(), p.radius.data(), int(n_old), int(n), skin_, box_};
  const int* old_rows = row_start.data();
  DeviceArray<int> counts(n), rows(n + 1);
  appended.resize(n);
  int* cnt = counts.data();
  int* app = appended.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int c = 0;
    pairs.of(int(i), [&](int) { ++c; });
    app[i] = c;
    cnt[i] = c + (i < n_old ? old_rows[i + 1] - old_rows[i] : 0);
  });
  check_pair_count(p, transform_reduce_index(
                          n, [=] WINNOW_HD(std::size_t i) { return std::int64_t(cnt[i]); }, std::int64_t(0),
                          SumOp{}));
  const int total = exclusive_scan(counts.data(), rows.data(), n);
  copy_host_to_device(rows.data() + n, &total, sizeof(int));
  const std::size_t m = std::size_t(total);
  const bool rolling = !rolling_spring.empty();
  DeviceArray<int> new_partner(m);
  DeviceArray<Vec3> new_shear(m), new_rolling(rolling ? m : 0);
  DeviceArray<std::uint8_t> new_touching(m);
  moved.resize(partner.size());
  int* np = new_partner.data();
  Vec3* ns = new_shear.data();
  Vec3* nr = rolling ? new_rolling.data() : nullptr;
  std::uint8_t* nt = new_touching.data();
  int* mv = moved.data();
  const int* old_part = partner.data();
  const Vec3* os = shear.data();
  const Vec3* orl = rolling ? rolling_spring.data() : nullptr;
  const std::uint8_t* ot = touching.data();
  const int* nrow = rows.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int q = nrow[i];
    if (i < n_old)
      for (int k = old_rows[i]; k < old_rows[i + 1]; ++k, ++q) {
        np[q] = old_part[k];
        ns[q] = os[k];
        if (nr) nr[q] = orl[k];
        nt[q] = ot[k];
        mv[k] = q;
      }
    // New pairs were apart (insertion places spheres clear of the others).
    pairs.of(int(i), [&](int j) {
      np[q] = j;
      ns[q] = Vec3{};
      if (nr) nr[q] = Vec3{};
      nt[q] = 0;
      ++q;
    });
  });
  take_rows(rows, new_partner, new_shear, new_rolling, new_touching);
}

// The reverse view after an append without a sort of all pairs: the old
// partners' groups keep their starts (every new pair's partner is a
// newcomer, behind them) with their pairs renumbered; the newcomers' groups
// follow, from a stable sort of the appended pairs alone (the tails of the
// rows, in pair order) by partner.
void NeighborList::append_reverse(std::size_t n, std::size_t n_old, const DeviceArray<int>& moved,
                                  const DeviceArray<int>& appended) {
  const std::size_t m_old = reverse_pair.size(), m = partner.size(), added = n - n_old;
  DeviceArray<int> new_pair(m), new_start(n + 1), offset(n);
  int* rp = new_pair.data();
  int* start = new_start.data();
  const int* mv = moved.data();
  const int* old_pair = reverse_pair.data();
  const int* old_start = reverse_start.data();
  parallel_for(m_old, [=] WINNOW_HD(std::size_t q) { rp[q] = mv[old_pair[q]]; });
  parallel_for(n_old + 1, [=] WINNOW_HD(std::size_t a) { start[a] = old_start[a]; });
  const std::size_t m_app = std::size_t(exclusive_scan(appended.data(), offset.data(), n));
  if (m_old + m_app != m) throw std::logic_error("neighbour-list append: the pair counts disagree");
  DeviceArray<int> keys(m_app), tail_start(added + 1);
  int* key = keys.data();
  int* tail = rp + m_old;
  const int* off = offset.data();
  const int* app = appended.data();
  const int* rows = row_start.data();
  const int* part = partner.data();
  const int first_new = int(n_old);
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const int end = rows[i + 1];
    int t = off[i];
    for (int q = end - app[i]; q < end; ++q, ++t) {
      key[t] = part[q] - first_new;
      tail[t] = q;
    }
  });
  if (m_app > 0) stable_sort_by_key(keys.data(), tail, m_app);
  lower_bound_of_each(keys.data(), m_app, int(added + 1), tail_start.data());
  const int* ts = tail_start.data();
  const int m0 = int(m_old);
  parallel_for(added, [=] WINNOW_HD(std::size_t k) { start[first_new + 1 + k] = m0 + ts[k + 1]; });
  reverse_pair.swap(new_pair);
  reverse_start.swap(new_start);
}

void NeighborList::take_rows(DeviceArray<int>& rows, DeviceArray<int>& partners, DeviceArray<Vec3>& springs,
                             DeviceArray<Vec3>& rolling, DeviceArray<std::uint8_t>& touching_flags) {
  row_start.swap(rows);
  partner.swap(partners);
  shear.swap(springs);
  rolling_spring.swap(rolling);
  touching.swap(touching_flags);
}

void NeighborList::reset_shares(std::size_t m) {
  force_on_j.resize(m);
  torque_on_j.resize(m);
  force_on_j.fill_zero();
  torque_on_j.fill_zero();
}

void NeighborList::release_build_scratch() {
  keys_.release();
  order_.release();
  counts_.release();
  cell_start_.release();
  cell_end_.release();
  cells_.release();
  bucket_start_.release();
  cells_scratch_.release();
  cell_index_.release();
  cell_bucket_.release();
  cell_perm_.release();
}

NeighborListState NeighborList::save() const {
  NeighborListState s;
  s.rebuilds = rebuilds_;
  for_each_list_field(s, *this, [](const char*, auto& host, const auto& device, ListFieldLength) {
    host = device.to_host();
  });
  return s;
}

void NeighborList::add_to(DemStateView& v) const {
  v.rebuilds = rebuilds_;
  v.list.clear();
  for_each_list_field(*this, [&](const char* section, const auto& device, ListFieldLength) {
    v.list.push_back({section, StateArray::of(device)});
  });
}

void NeighborList::restore(const NeighborListState& s, std::size_t n) {
  const std::size_t m = s.partner.size();
  bool fits = true;
  for_each_list_field(s, [&](const char*, const auto& field, ListFieldLength length) {
    const bool may_be_empty = length == ListFieldLength::optional_pairs && field.empty();
    fits = fits && (field.size() == list_field_size(length, n, m) || may_be_empty);
  });
  if (!fits) throw std::invalid_argument("neighbour-list state does not match the particle count");
  rebuilds_ = s.rebuilds;
  for_each_list_field(*this, s, [&](const char*, auto& device, const auto& host, ListFieldLength length) {
    if (length != ListFieldLength::optional_pairs) {
      device.assign(host);
      return;
    }
    // The rolling springs: a checkpoint of a list that kept them restored
    // into one that does not drops them (nothing reads them); the other
    // way, they start at zero.
    if (!rolling_springs_) {
      device.resize(0);
    } else if (host.size() == m) {
      device.assign(host);
    } else {
      device.resize(m);
      device.fill_zero();
    }
  });
  // The partners' force slots are not saved: each step's pair pass writes
  // those of the touching pairs before anything reads them, and the others
  // are zero (compute_pair_forces zeroes a slot when its contact ends).
  reset_shares(m);
  moved_.clear();
  built_ = true;
}

}  // namespace winnow
