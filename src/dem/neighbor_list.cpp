#include "dem/neighbor_list.hpp"

#include <cfloat>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <thrust/binary_search.h>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "core/permute.hpp"

namespace winnow {

namespace {

struct Bounds {
  Vec3 lo, hi;
  double max_radius;
};

struct BoundsOp {
  WINNOW_HD Bounds operator()(const Bounds& a, const Bounds& b) const {
    return {{fmin(a.lo.x, b.lo.x), fmin(a.lo.y, b.lo.y), fmin(a.lo.z, b.lo.z)},
            {fmax(a.hi.x, b.hi.x), fmax(a.hi.y, b.hi.y), fmax(a.hi.z, b.hi.z)},
            fmax(a.max_radius, b.max_radius)};
  }
};

struct ParticleBounds {
  const Vec3* pos;
  const double* radius;
  // A non-finite position widens the bounds to infinity (fmin/fmax would
  // skip a NaN), so bin_and_sort sees it and stops the run.
  WINNOW_HD Bounds operator()(std::size_t i) const {
    const Vec3 x = pos[i];
    if (!(fabs(x.x) <= DBL_MAX && fabs(x.y) <= DBL_MAX && fabs(x.z) <= DBL_MAX))
      return {{-INFINITY, -INFINITY, -INFINITY}, {INFINITY, INFINITY, INFINITY}, radius[i]};
    return {x, x, radius[i]};
  }
};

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

// Bits needed to count 0 .. n-1.
int bits_for(int n) {
  int b = 0;
  while ((1 << b) < n) ++b;
  return b;
}

// Z-order (Morton) code of a bin: the bits of its three coordinates
// interleaved, lowest first, each axis with as many bits as it needs. Sorting
// particles by it keeps bins that are close in space close in memory.
WINNOW_HD_INLINE std::uint32_t morton_key(unsigned cx, unsigned cy, unsigned cz, int bx, int by, int bz) {
  std::uint32_t key = 0;
  int out = 0;
  const int top = bx > by ? (bx > bz ? bx : bz) : (by > bz ? by : bz);
  for (int b = 0; b < top; ++b) {
    if (b < bx) key |= ((cx >> b) & 1u) << out++;
    if (b < by) key |= ((cy >> b) & 1u) << out++;
    if (b < bz) key |= ((cz >> b) & 1u) << out++;
  }
  return key;
}

// Bin index c along an axis of n bins, wrapped if periodic; -1 if outside.
WINNOW_HD_INLINE int wrap_bin(int c, int n, bool periodic) {
  if (c >= 0 && c < n) return c;
  if (!periodic) return -1;
  return c < 0 ? c + n : c - n;
}

// Visits every particle j > i in the 27 bins around particle i that lies
// within the neighbour cutoff r_i + r_j + skin.
struct BinGrid {
  const Vec3* pos;
  const double* radius;
  const std::uint32_t* cell_of;  // row-major bin index of each (sorted) particle
  const int* cell_start;         // particles of bin c are [cell_start[c], cell_end[c])
  const int* cell_end;
  int nx, ny, nz;
  double skin;
  PeriodicBox box;  // periodic axes: neighbour bins wrap, distances to the nearest image

  template <class Visit>
  WINNOW_HD void for_each_neighbor(int i, Visit&& visit) const {
    const std::uint32_t key = cell_of[i];
    const int cx = int(key % unsigned(nx));
    const int cy = int((key / unsigned(nx)) % unsigned(ny));
    const int cz = int(key / (unsigned(nx) * unsigned(ny)));
    const Vec3 xi = pos[i];
    const double ri = radius[i];
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = wrap_bin(cz + dz, nz, box.periodic[2]);
      if (z < 0) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = wrap_bin(cy + dy, ny, box.periodic[1]);
        if (y < 0) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = wrap_bin(cx + dx, nx, box.periodic[0]);
          if (x < 0) continue;
          const unsigned c = (unsigned(z) * unsigned(ny) + unsigned(y)) * unsigned(nx) + unsigned(x);
          const int end = cell_end[c];
          for (int j = cell_start[c] > i + 1 ? cell_start[c] : i + 1; j < end; ++j) {
            const double cut = ri + radius[j] + skin;
            if (norm2(box.minimum_image(xi - pos[j])) < cut * cut) visit(j);
          }
        }
      }
    }
  }
};

}  // namespace

bool NeighborList::needs_rebuild(const Particles& p) const {
  if (!built_ || pos_at_build_.size() != p.size()) return true;
  if (p.size() == 0) return false;
  const double max2 =
      transform_reduce_index(p.size(), Displacement2{p.pos.data(), pos_at_build_.data(), box_}, 0.0, MaxOp{});
  return max2 > 0.25 * skin_ * skin_;
}

void NeighborList::bin_and_sort(Particles& p, const std::uint8_t* remove, std::size_t n_keep) {
  const std::size_t n = p.size();
  const double inf = INFINITY;
  const Bounds b = transform_reduce_index(n, ParticleBounds{p.pos.data(), p.radius.data()},
                                          Bounds{{inf, inf, inf}, {-inf, -inf, -inf}, 0.0}, BoundsOp{});
  for (double v : {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z})
    if (!std::isfinite(v))
      throw std::runtime_error("a particle position is not finite (NaN or infinity): the simulation has "
                               "become unstable; reduce the time step");
  // Bins at least one cutoff wide; widened if the particles spread so far
  // that a dense grid would need more than max(8n, 2^20) bins or the Morton
  // code more than 31 bits.
  double h = 2.0 * b.max_radius + skin_;
  const double max_cells = std::fmax(8.0 * double(n), double(1 << 20));
  // A periodic axis is tiled exactly by its bins, from the box's lo face.
  const double box_lo[3] = {box_.lo.x, box_.lo.y, box_.lo.z}, box_hi[3] = {box_.hi.x, box_.hi.y, box_.hi.z};
  const double part_lo[3] = {b.lo.x, b.lo.y, b.lo.z}, part_hi[3] = {b.hi.x, b.hi.y, b.hi.z};
  double width[3], origin[3];
  for (;;) {
    for (int d = 0; d < 3; ++d) {
      if (box_.periodic[d]) {
        const double period = box_hi[d] - box_lo[d];
        dims_[d] = int(std::fmin(std::floor(period / h), 1e9));
        if (dims_[d] < 3)
          throw std::invalid_argument(fmt::format(
              "the periodic {} axis is {:.4g} m long, less than three neighbour bins of {:.4g} m (largest diameter "
              "plus skin): make the periodic box longer or the skin smaller",
              "xyz"[d], period, h));
        width[d] = period / dims_[d];
        origin[d] = box_lo[d];
      } else {
        dims_[d] = int(std::fmin(std::floor((part_hi[d] - part_lo[d]) / h), 1e9)) + 1;
        width[d] = h;
        origin[d] = part_lo[d];
      }
    }
    const double cells = double(dims_[0]) * dims_[1] * dims_[2];
    const int bits = bits_for(dims_[0]) + bits_for(dims_[1]) + bits_for(dims_[2]);
    if (cells <= max_cells && bits <= 31) break;
    h *= std::fmax(std::cbrt(cells / max_cells), 1.26) * 1.01;
  }
  bin_size_ = h;
  bin_width_ = {width[0], width[1], width[2]};
  grid_origin_ = {origin[0], origin[1], origin[2]};

  keys_.resize(n);
  order_.resize(n);
  std::uint32_t* keys = keys_.data();
  int* order = order_.data();
  const Vec3* pos = p.pos.data();
  const Vec3 o = grid_origin_;
  const int nx = dims_[0], ny = dims_[1], nz = dims_[2];
  const int bx = bits_for(nx), by = bits_for(ny), bz = bits_for(nz);
  const Vec3 w = bin_width_;
  auto bin_of = [=] WINNOW_HD(Vec3 x, int& cx, int& cy, int& cz) {
    cx = int((x.x - o.x) / w.x);
    cy = int((x.y - o.y) / w.y);
    cz = int((x.z - o.z) / w.z);
    cx = cx > 0 ? cx : 0;
    cy = cy > 0 ? cy : 0;
    cz = cz > 0 ? cz : 0;
    cx = cx < nx ? cx : nx - 1;
    cy = cy < ny ? cy : ny - 1;
    cz = cz < nz ? cz : nz - 1;
  };
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int cx, cy, cz;
    bin_of(pos[i], cx, cy, cz);
    // Particles to remove sort behind all others (Morton codes use <= 31 bits).
    keys[i] = remove && remove[i] ? 0xFFFFFFFFu : morton_key(unsigned(cx), unsigned(cy), unsigned(cz), bx, by, bz);
    order[i] = int(i);
  });
  stable_sort_by_key(keys, order, n);
  p.permute(order_);
  p.truncate(n_keep);

  // Each bin's particles are now contiguous; record where, by row-major bin.
  const std::size_t ncells = std::size_t(nx) * ny * nz;
  cell_of_.resize(n_keep);
  cell_start_.resize(ncells);
  cell_end_.resize(ncells);
  cell_start_.fill_zero();
  cell_end_.fill_zero();
  std::uint32_t* cell_of = cell_of_.data();
  int* start = cell_start_.data();
  int* end = cell_end_.data();
  const Vec3* sorted = p.pos.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
    int cx, cy, cz;
    bin_of(sorted[k], cx, cy, cz);
    const std::uint32_t c = (unsigned(cz) * unsigned(ny) + unsigned(cy)) * unsigned(nx) + unsigned(cx);
    cell_of[k] = c;
    if (k == 0 || keys[k] != keys[k - 1]) start[c] = int(k);
    if (k + 1 == n_keep || keys[k] != keys[k + 1]) end[c] = int(k + 1);
  });
}

void NeighborList::count_and_fill(Particles& p) {
  const std::size_t n = p.size();
  const BinGrid grid{p.pos.data(), p.radius.data(), cell_of_.data(), cell_start_.data(), cell_end_.data(),
                     dims_[0],     dims_[1],        dims_[2],        skin_,              box_};
  counts_.resize(n + 1);
  int* counts = counts_.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int c = 0;
    grid.for_each_neighbor(int(i), [&](int) { ++c; });
    counts[i] = c;
  });
  counts_.resize(n);
  row_start.resize(n + 1);
  const int total = exclusive_scan(counts_.data(), row_start.data(), n);
  copy_host_to_device(row_start.data() + n, &total, sizeof(int));

  partner.resize(std::size_t(total));
  partner_id.resize(std::size_t(total));
  int* part = partner.data();
  std::int64_t* pid = partner_id.data();
  const int* rows = row_start.data();
  const std::int64_t* ids = p.id.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    int k = rows[i];
    grid.for_each_neighbor(int(i), [&](int j) {
      part[k] = j;
      pid[k] = ids[j];
      ++k;
    });
  });
}

void NeighborList::carry_history(const DeviceArray<int>& old_row_start,
                                 const DeviceArray<std::int64_t>& old_partner_id,
                                 const DeviceArray<Vec3>& old_shear, const DeviceArray<Vec3>& old_rolling,
                                 const Particles& p) {
  shear.resize(partner.size());
  rolling_spring.resize(partner.size());
  if (partner.empty()) return;
  Vec3* sh = shear.data();
  Vec3* rs = rolling_spring.data();
  const int* rows = row_start.data();
  const int* part = partner.data();
  const int* order = order_.data();  // new index -> old index
  const std::int64_t* ids = p.id.data();
  const int old_n = old_row_start.empty() ? 0 : int(old_row_start.size()) - 1;
  const int* old_rows = old_row_start.data();
  const std::int64_t* old_pid = old_partner_id.data();
  const Vec3* old_sh = old_shear.data();
  const Vec3* old_rs = old_rolling.data();
  parallel_for(p.size(), [=] WINNOW_HD(std::size_t i) {
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      Vec3 s{}, r{};
      const int j = part[k];
      const int oi = order[i], oj = order[j];
      if (oi < old_n && oj < old_n) {
        // The old list stored the pair in the row of whichever came first.
        const int row = oi < oj ? oi : oj;
        const std::int64_t want = oi < oj ? ids[j] : ids[i];
        for (int q = old_rows[row]; q < old_rows[row + 1]; ++q)
          if (old_pid[q] == want) {
            // Springs are stored as seen from the row's particle; a pair
            // whose order flipped sees them reversed.
            const double sign = row == oi ? 1.0 : -1.0;
            s = sign * old_sh[q];
            r = sign * old_rs[q];
            break;
          }
      }
      sh[k] = s;
      rs[k] = r;
    }
  });
}

void NeighborList::build_reverse(std::size_t n) {
  const std::size_t m = partner.size();
  DeviceArray<int> keys(partner);
  reverse_pair.resize(m);
  int* rp = reverse_pair.data();
  parallel_for(m, [=] WINNOW_HD(std::size_t k) { rp[k] = int(k); });
  stable_sort_by_key(keys.data(), rp, m);
  reverse_slot.resize(m);
  int* slot = reverse_slot.data();
  parallel_for(m, [=] WINNOW_HD(std::size_t q) { slot[rp[q]] = int(q); });
  reverse_start.resize(n + 1);
  thrust::lower_bound(WINNOW_THRUST_POLICY, keys.data(), keys.data() + m, thrust::counting_iterator<int>(0),
                      thrust::counting_iterator<int>(int(n + 1)), reverse_start.data());
}

void NeighborList::rebuild(Particles& p, WallContacts& walls, const std::uint8_t* remove, std::size_t removed) {
  const std::size_t n = p.size();
  if (removed > n) throw std::invalid_argument("asked to remove more particles than there are");
  if (n > std::size_t(2147483647)) throw std::runtime_error("more than 2^31 particles are not supported");
  DeviceArray<int> old_row_start;
  DeviceArray<std::int64_t> old_partner_id;
  DeviceArray<Vec3> old_shear, old_rolling;
  if (built_) {  // rows indexed by the current (pre-sort) order; appended particles have none
    old_row_start.swap(row_start);
    old_partner_id.swap(partner_id);
    old_shear.swap(shear);
    old_rolling.swap(rolling_spring);
  }
  const std::size_t n_keep = n - removed;
  if (n_keep == 0) {
    p.truncate(0);
    walls.clear();
    row_start.resize(1);
    row_start.fill_zero();
    reverse_start = row_start;
    partner.resize(0);
    partner_id.resize(0);
    shear.resize(0);
    rolling_spring.resize(0);
    reverse_pair.resize(0);
    reverse_slot.resize(0);
  } else {
    bin_and_sort(p, remove, n_keep);
    walls.permute(order_, n_keep);
    count_and_fill(p);
    carry_history(old_row_start, old_partner_id, old_shear, old_rolling, p);
    build_reverse(n_keep);
  }
  const std::size_t m = partner.size();
  force_on_j.resize(m);
  torque_on_j.resize(m);
  // Marked touching so the next force pass clears the springs of pairs
  // that turn out apart.
  touching.resize(m);
  std::uint8_t* t = touching.data();
  parallel_for(m, [=] WINNOW_HD(std::size_t k) { t[k] = 1; });
  pos_at_build_ = p.pos;
  built_ = true;
  ++rebuilds_;
}

NeighborListState NeighborList::save() const {
  NeighborListState s;
  s.rebuilds = rebuilds_;
  s.pos_at_build = pos_at_build_.to_host();
  s.row_start = row_start.to_host();
  s.partner = partner.to_host();
  s.reverse_start = reverse_start.to_host();
  s.reverse_pair = reverse_pair.to_host();
  s.reverse_slot = reverse_slot.to_host();
  s.partner_id = partner_id.to_host();
  s.shear = shear.to_host();
  s.rolling_spring = rolling_spring.to_host();
  s.force_on_j = force_on_j.to_host();
  s.torque_on_j = torque_on_j.to_host();
  s.touching = touching.to_host();
  return s;
}

void NeighborList::restore(const NeighborListState& s, std::size_t n) {
  const std::size_t m = s.partner.size();
  const bool rows_fit = s.row_start.size() == n + 1 && s.reverse_start.size() == n + 1 && s.pos_at_build.size() == n;
  const bool pairs_fit = s.reverse_pair.size() == m && s.reverse_slot.size() == m && s.partner_id.size() == m &&
                         s.shear.size() == m && s.rolling_spring.size() == m && s.force_on_j.size() == m &&
                         s.torque_on_j.size() == m && s.touching.size() == m;
  if (!rows_fit || !pairs_fit) throw std::invalid_argument("neighbour-list state does not match the particle count");
  rebuilds_ = s.rebuilds;
  pos_at_build_.assign(s.pos_at_build);
  row_start.assign(s.row_start);
  partner.assign(s.partner);
  reverse_start.assign(s.reverse_start);
  reverse_pair.assign(s.reverse_pair);
  reverse_slot.assign(s.reverse_slot);
  partner_id.assign(s.partner_id);
  shear.assign(s.shear);
  rolling_spring.assign(s.rolling_spring);
  force_on_j.assign(s.force_on_j);
  torque_on_j.assign(s.torque_on_j);
  touching.assign(s.touching);
  built_ = true;
}

}  // namespace winnow
