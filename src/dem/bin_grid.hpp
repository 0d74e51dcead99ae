#pragma once
// The one way Winnow bins particles on a grid, shared by the contact
// neighbour search (dem/neighbor_list: a grid per size level) and the
// coupling's particle bins (coupling/particle_bins: a grid sized for its
// sampling spheres): the particles' extent, how bins tile each axis, and
// which bin a particle falls in. Each then indexes its bins its own way
// (Morton keys and hashed levels for contacts, dense row-major ranges for
// the coupling's searches), which is what their searches need.
//
// Bounds: an open axis starts at the particles' lowest coordinate and is
// covered by whole bins; a periodic axis (PeriodicBox) is tiled exactly by
// whole bins from the box's lo face. A position is put in the bin its
// coordinate falls in, clamped into the grid, so a particle exactly on the
// last face (or one rounding puts outside) stays in the edge bin.
//
// No kernels here (the functors are WINNOW_HD code for the builders'
// reductions): include it anywhere.
#include <cfloat>
#include <cmath>
#include <cstdint>

#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/periodic_box.hpp"

namespace winnow {

// The particles' bounding box and radius range.
struct ParticleExtent {
  Vec3 lo, hi;
  double min_radius, max_radius;

  static ParticleExtent empty() {
    return {{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}, INFINITY, 0.0};
  }
  // False when some position was not finite (the bounds are then infinite).
  bool finite() const {
    return std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(lo.z) && std::isfinite(hi.x) &&
           std::isfinite(hi.y) && std::isfinite(hi.z);
  }
};

struct ParticleExtentOp {
  WINNOW_HD ParticleExtent operator()(const ParticleExtent& a, const ParticleExtent& b) const {
    return {{fmin(a.lo.x, b.lo.x), fmin(a.lo.y, b.lo.y), fmin(a.lo.z, b.lo.z)},
            {fmax(a.hi.x, b.hi.x), fmax(a.hi.y, b.hi.y), fmax(a.hi.z, b.hi.z)},
            fmin(a.min_radius, b.min_radius),
            fmax(a.max_radius, b.max_radius)};
  }
};

// One particle's extent, for transform_reduce_index: its position (wrapped
// into `box` when `wrap`), and its radius unless it is flagged in `remove`
// (the grid still covers it). A non-finite position widens the bounds to
// infinity (fmin/fmax would skip a NaN), so the builder sees it and stops
// the run.
struct ParticleExtentOf {
  const Vec3* pos;
  const double* radius;
  const std::uint8_t* remove;  // may be null
  PeriodicBox box;
  bool wrap;
  WINNOW_HD ParticleExtent operator()(std::size_t i) const {
    const Vec3 x = pos[i];
    const bool gone = remove && remove[i];
    const double r_lo = gone ? INFINITY : radius[i], r_hi = gone ? 0.0 : radius[i];
    if (!(fabs(x.x) <= DBL_MAX && fabs(x.y) <= DBL_MAX && fabs(x.z) <= DBL_MAX))
      return {{-INFINITY, -INFINITY, -INFINITY}, {INFINITY, INFINITY, INFINITY}, r_lo, r_hi};
    const Vec3 w = wrap ? box.wrap(x) : x;
    return {w, w, r_lo, r_hi};
  }
};

// Bins along one axis.
struct AxisBins {
  double origin = 0.0, width = 1.0;
  int count = 1;
};

// Tiles one axis with bins of side at least h: a periodic axis [box_lo,
// box_hi) exactly, by floor(period / h) bins (at least 1, at most
// max_count); an open one from the particles' lo to their hi, by bins of
// side h, widened where more than max_count - 2 of them would be needed.
inline AxisBins tile_axis(bool periodic, double box_lo, double box_hi, double lo, double hi, double h,
                          int max_count) {
  AxisBins a;
  if (periodic) {
    const double period = box_hi - box_lo;
    a.count = int(std::fmin(std::fmax(1.0, std::floor(period / h)), double(max_count)));
    a.width = period / a.count;
    a.origin = box_lo;
    return a;
  }
  const double extent = hi - lo;
  a.width = std::fmax(h, extent / double(max_count - 2));
  a.count = int(std::floor(extent / a.width)) + 1;
  a.origin = lo;
  return a;
}

// The bin of coordinate x along an axis, clamped into [0, count).
WINNOW_HD_INLINE int bin_on_axis(double x, double origin, double width, int count) {
  int c = int((x - origin) / width);
  c = c > 0 ? c : 0;
  return c < count ? c : count - 1;
}

}  // namespace winnow
