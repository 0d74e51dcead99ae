#include "coupling/particle_bins.hpp"

#include <cfloat>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "dem/bin_grid.hpp"
#include "dem/unstable_state.hpp"

namespace winnow {

void ParticleBins::plan(Vec3 lo, Vec3 hi, double bin, std::size_t n) {
  const double p_lo[3] = {lo.x, lo.y, lo.z}, p_hi[3] = {hi.x, hi.y, hi.z};
  const double b_lo[3] = {box_.lo.x, box_.lo.y, box_.lo.z}, b_hi[3] = {box_.hi.x, box_.hi.y, box_.hi.z};
  // Guard against absurd bin counts: a fine bin over a wide scatter of
  // particles (a few escaping ones, a tall freeboard) would ask for more
  // bins than memory holds, or than an int counts. The dense grid is kept
  // to max(8 n, 2^20) bins (and at most 2^30: keys are ints); beyond that
  // the bins grow, by the cube root of the excess, repeated until it fits.
  // Larger bins only make searches visit more candidates: a search covers
  // every bin its sphere overlaps, so no result changes. bins_grown() tells
  // whether it happened.
  const double budget = std::fmin(std::fmax(8.0 * double(n), double(1 << 20)), double(1 << 30));
  double h = bin;
  grown_ = false;
  double origin[3], width[3];
  for (;;) {
    double cells = 1.0;
    for (int d = 0; d < 3; ++d) {
      // The axis as dem/bin_grid.hpp tiles it (the budget, not a per-axis
      // cap, bounds the count here: the cap only keeps it an int).
      const AxisBins a = tile_axis(box_.periodic[d], b_lo[d], b_hi[d], n ? p_lo[d] : 0.0, n ? p_hi[d] : 0.0, h,
                                   2000000000);
      width[d] = a.width;
      origin[d] = a.origin;
      dims_[d] = a.count;
      cells *= double(a.count);
    }
    if (cells <= budget) break;
    h *= 1.01 * std::cbrt(cells / budget);
    grown_ = true;
  }
  origin_ = {origin[0], origin[1], origin[2]};
  width_ = {width[0], width[1], width[2]};
}

void ParticleBins::sort_and_fill(const Vec3* pos, const double* radius, std::size_t n) {
  const std::size_t cells = std::size_t(dims_[0]) * std::size_t(dims_[1]) * std::size_t(dims_[2]);
  keys_.resize(n);
  index.resize(n);
  int* keys = keys_.data();
  int* order = index.data();
  const PeriodicBox box = box_;
  const Vec3 o = origin_, w = width_;
  const int nx = dims_[0], ny = dims_[1], nz = dims_[2];
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const Vec3 x = box.wrap(pos[i]);
    const int cx = bin_on_axis(x.x, o.x, w.x, nx), cy = bin_on_axis(x.y, o.y, w.y, ny),
              cz = bin_on_axis(x.z, o.z, w.z, nz);
    keys[i] = (cz * ny + cy) * nx + cx;
    order[i] = int(i);
  });
  stable_sort_by_key(keys, order, n);

  sorted_pos.resize(n);
  sorted_radius.resize(n);
  bin_start.resize(cells);
  bin_end.resize(cells);
  bin_start.fill_zero();
  bin_end.fill_zero();
  Vec3* spos = sorted_pos.data();
  double* srad = sorted_radius.data();
  int* start = bin_start.data();
  int* end = bin_end.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t k) {
    const int i = order[k];
    spos[k] = box.wrap(pos[i]);
    srad[k] = radius[i];
    // Each bin's run is written by its first and last slot only.
    if (k == 0 || keys[k] != keys[k - 1]) start[keys[k]] = int(k);
    if (k + 1 == n || keys[k + 1] != keys[k]) end[keys[k]] = int(k + 1);
  });
}

void ParticleBins::build(const Vec3* pos, const double* radius, std::size_t n, double bin, const PeriodicBox& box) {
  if (!(bin > 0.0) || !std::isfinite(bin)) throw std::invalid_argument("particle bins: the bin side must be positive");
  if (n > std::size_t(2147483647)) throw std::runtime_error("particle bins: more than 2^31 particles");
  for (int d = 0; d < 3; ++d) {
    const double lo = d == 0 ? box.lo.x : (d == 1 ? box.lo.y : box.lo.z);
    const double hi = d == 0 ? box.hi.x : (d == 1 ? box.hi.y : box.hi.z);
    if (box.periodic[d] && !(hi - lo > 0.0 && std::isfinite(hi - lo)))
      throw std::invalid_argument("particle bins: a periodic axis has no length");
  }
  box_ = box;
  ParticleExtent b{{0, 0, 0}, {0, 0, 0}, 0.0, 0.0};
  if (n > 0)
    b = transform_reduce_index(n, ParticleExtentOf{pos, radius, nullptr, box, true}, ParticleExtent::empty(),
                               ParticleExtentOp{});
  if (!b.finite())
    throw UnstableStateError("a particle position is not finite (NaN or infinity) in the coupling's particle "
                               "bins: the simulation has become unstable");
  max_radius_ = b.max_radius;
  plan(b.lo, b.hi, bin, n);
  sort_and_fill(pos, radius, n);
}

ParticleBinsView ParticleBins::view() const {
  ParticleBinsView v;
  v.bin_start = bin_start.data();
  v.bin_end = bin_end.data();
  v.index = index.data();
  v.pos = sorted_pos.data();
  v.radius = sorted_radius.data();
  v.n = index.size();
  v.origin = origin_;
  v.width = width_;
  for (int d = 0; d < 3; ++d) {
    v.dims[d] = dims_[d];
    v.periodic[d] = box_.periodic[d];
  }
  v.period = box_.hi - box_.lo;
  v.max_radius = max_radius_;
  return v;
}

}  // namespace winnow
