#include "coupling/particle_bins.hpp"

#include <cfloat>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "dem/unstable_state.hpp"

namespace winnow {

namespace {

struct BinBounds {
  Vec3 lo, hi;
  double max_radius;
};

struct BinBoundsOp {
  WINNOW_HD BinBounds operator()(const BinBounds& a, const BinBounds& b) const {
    return {{fmin(a.lo.x, b.lo.x), fmin(a.lo.y, b.lo.y), fmin(a.lo.z, b.lo.z)},
            {fmax(a.hi.x, b.hi.x), fmax(a.hi.y, b.hi.y), fmax(a.hi.z, b.hi.z)},
            fmax(a.max_radius, b.max_radius)};
  }
};

// Wrapped positions and radii; a non-finite position widens the bounds to
// infinity (fmin/fmax would skip a NaN) so build() reports it.
struct ParticleBinBounds {
  const Vec3* pos;
  const double* radius;
  PeriodicBox box;
  WINNOW_HD BinBounds operator()(std::size_t i) const {
    const Vec3 x = pos[i];
    if (!(fabs(x.x) <= DBL_MAX && fabs(x.y) <= DBL_MAX && fabs(x.z) <= DBL_MAX))
      return {{-INFINITY, -INFINITY, -INFINITY}, {INFINITY, INFINITY, INFINITY}, radius[i]};
    const Vec3 w = box.wrap(x);
    return {w, w, radius[i]};
  }
};

// Bin of a (wrapped) position along one axis, clamped into the grid.
WINNOW_HD_INLINE int bin_of(double x, double o, double w, int n) {
  int c = int((x - o) / w);
  c = c > 0 ? c : 0;
  return c < n ? c : n - 1;
}

}  // namespace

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
      double count;
      if (box_.periodic[d]) {
        const double period = b_hi[d] - b_lo[d];
        count = std::fmax(1.0, std::floor(period / h));
        width[d] = period / count;
        origin[d] = b_lo[d];
      } else {
        const double extent = n ? p_hi[d] - p_lo[d] : 0.0;
        width[d] = h;
        count = std::floor(extent / h) + 1.0;
        origin[d] = n ? p_lo[d] : 0.0;
      }
      dims_[d] = count < 2e9 ? int(count) : 2000000000;
      cells *= count;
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
    const int cx = bin_of(x.x, o.x, w.x, nx), cy = bin_of(x.y, o.y, w.y, ny), cz = bin_of(x.z, o.z, w.z, nz);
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
  const double inf = INFINITY;
  BinBounds b{{0, 0, 0}, {0, 0, 0}, 0.0};
  if (n > 0)
    b = transform_reduce_index(n, ParticleBinBounds{pos, radius, box},
                               BinBounds{{inf, inf, inf}, {-inf, -inf, -inf}, 0.0}, BinBoundsOp{});
  for (double v : {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z})
    if (!std::isfinite(v))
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
