#pragma once
// A uniform bin grid over the particles for the coupling's searches (the
// particle search grid of He et al. 2020, section 2.2.2): sampling spheres
// around particles (void fraction, Eq. 10) and around cell centres (Eqs. 11
// and 12, which search ceil(L / L_p) layers of bins). Its grid is sized for
// those searches, not for contacts, but is laid and filled the way the
// contact neighbour list's levels are (dem/bin_grid.hpp: the particles'
// extent, the tiling of each axis, a particle's bin).
//
// Particles are binned by a stable sort of their row-major bin index
// (CUB's radix sort on the GPU), so each bin's particles are contiguous in
// the sorted order and the order is the same on any thread count. The
// sorted copies of the positions (wrapped into the periodic box) and radii
// are kept next to the bin ranges, so a search reads contiguous memory.
//
// Grid (dem/bin_grid.hpp): on an open axis the bins start at the particles'
// lowest coordinate and cover them; a periodic axis (PeriodicBox) is tiled
// exactly by whole bins from its lo face, and searches see the periodic images of the
// particles, as many as lie within the reach (a sampling sphere larger than
// the period sees a particle more than once, each image once).
//
// This header holds no kernels: include it anywhere. The builder lives in
// particle_bins.cpp, a kernel file.
#include <cmath>
#include <cstddef>

#include "core/device_array.hpp"
#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/periodic_box.hpp"

namespace winnow {

// What kernels get (by value): raw pointers into the bins' arrays.
struct ParticleBinsView {
  const int* bin_start;   // per bin: its particles are sorted slots [bin_start, bin_end)
  const int* bin_end;
  const int* index;       // per sorted slot: the particle's index in the input arrays
  const Vec3* pos;        // per sorted slot: position (wrapped into the box on periodic axes)
  const double* radius;   // per sorted slot
  std::size_t n;          // particles
  Vec3 origin;            // lower corner of bin (0, 0, 0)
  Vec3 width;             // bin side per axis
  int dims[3];
  bool periodic[3];
  Vec3 period;            // box length on periodic axes
  double max_radius;      // largest particle radius (0 without particles)

  // Calls visit(begin, end, shift) for every non-empty bin that overlaps the
  // sphere of radius `reach` around x: its particles are the sorted slots
  // [begin, end), and the image of slot s to use is pos[s] + shift (shift is
  // zero except across periodic faces). Covers as many layers of bins as
  // the reach needs; bins whose box lies farther than `reach` are skipped.
  // Order: z, then y, then x bin, increasing; the same on every run.
  template <class Visit>
  WINNOW_HD_INLINE void for_each_bin(Vec3 x, double reach, Visit&& visit) const {
    const double xs[3] = {x.x, x.y, x.z}, os[3] = {origin.x, origin.y, origin.z};
    const double ws[3] = {width.x, width.y, width.z}, ls[3] = {period.x, period.y, period.z};
    int lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      double a = floor((xs[d] - reach - os[d]) / ws[d]), b = floor((xs[d] + reach - os[d]) / ws[d]);
      if (!periodic[d]) {
        a = a > 0.0 ? a : 0.0;
        b = b < double(dims[d] - 1) ? b : double(dims[d] - 1);
      }
      if (!(a <= b)) return;  // misses the grid (or a non-finite point)
      lo[d] = int(a);
      hi[d] = int(b);
    }
    const double reach2 = reach * reach;
    for (int cz = lo[2]; cz <= hi[2]; ++cz) {
      int wz;
      double sz;
      const double gz = gap(2, cz, xs[2], os[2], ws[2], ls[2], wz, sz);
      if (gz * gz > reach2) continue;
      for (int cy = lo[1]; cy <= hi[1]; ++cy) {
        int wy;
        double sy;
        const double gy = gap(1, cy, xs[1], os[1], ws[1], ls[1], wy, sy);
        if (gz * gz + gy * gy > reach2) continue;
        for (int cx = lo[0]; cx <= hi[0]; ++cx) {
          int wx;
          double sx;
          const double gx = gap(0, cx, xs[0], os[0], ws[0], ls[0], wx, sx);
          if (gz * gz + gy * gy + gx * gx > reach2) continue;
          const std::size_t b = (std::size_t(wz) * std::size_t(dims[1]) + std::size_t(wy)) * std::size_t(dims[0]) +
                                std::size_t(wx);
          const int s = bin_start[b], e = bin_end[b];
          if (e > s) visit(s, e, Vec3{sx, sy, sz});
        }
      }
    }
  }

  // Calls visit(slot, image) for every particle image in the bins that
  // for_each_bin visits: every particle whose image lies within `reach` of
  // x is among them (others may be too; the caller tests the distance).
  template <class Visit>
  WINNOW_HD_INLINE void for_each_candidate(Vec3 x, double reach, Visit&& visit) const {
    const Vec3* p = pos;
    for_each_bin(x, reach, [&](int s, int e, Vec3 shift) {
      for (int k = s; k < e; ++k) visit(k, p[k] + shift);
    });
  }

  // Distance along axis d from coordinate x to bin c (unwrapped index); the
  // bin's wrapped index and the periodic shift of its particles' images.
  WINNOW_HD_INLINE double gap(int d, int c, double x, double o, double w, double l, int& wrapped,
                              double& shift) const {
    const double lo_face = o + double(c) * w, hi_face = lo_face + w;
    const int n = dims[d];
    int k = 0;
    if (periodic[d]) k = c >= 0 ? c / n : -((-c + n - 1) / n);
    wrapped = c - k * n;
    shift = double(k) * l;
    return x < lo_face ? lo_face - x : (x > hi_face ? x - hi_face : 0.0);
  }
};

class ParticleBins {
 public:
  // Bins the n particles at pos/radius (kernel memory) with bins of side at
  // least `bin` (the caller's choice; searches of any reach work with any
  // bin, but one about the reach is fastest). Bins grow beyond `bin` where
  // it would give more than max(8 n, 2^20) of them (see plan()). Throws
  // std::invalid_argument for a bin that is not positive and finite or a
  // periodic axis of no length, std::runtime_error for a non-finite position.
  void build(const Vec3* pos, const double* radius, std::size_t n, double bin, const PeriodicBox& box = {});

  ParticleBinsView view() const;
  std::size_t size() const { return index.size(); }
  std::size_t bin_count() const { return bin_start.size(); }
  const int* dims() const { return dims_; }
  Vec3 width() const { return width_; }
  double max_radius() const { return max_radius_; }
  // True when the last build had to grow the bins beyond the side asked for.
  bool bins_grown() const { return grown_; }

  DeviceArray<int> bin_start, bin_end;  // per bin
  DeviceArray<int> index;               // per sorted slot
  DeviceArray<Vec3> sorted_pos;
  DeviceArray<double> sorted_radius;

  // Building blocks of build(); public only because CUDA's extended lambdas
  // may not live in private member functions.
  void plan(Vec3 lo, Vec3 hi, double bin, std::size_t n);
  void sort_and_fill(const Vec3* pos, const double* radius, std::size_t n);

 private:
  PeriodicBox box_;
  Vec3 origin_, width_;
  int dims_[3] = {1, 1, 1};
  double max_radius_ = 0.0;
  bool grown_ = false;
  DeviceArray<int> keys_;
};

}  // namespace winnow
