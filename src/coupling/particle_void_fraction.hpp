#pragma once
// Local void fraction of each particle (He et al. 2020, Eq. 10, after
// Kuang et al. 2008): a sampling sphere S_i of `sampling_ratio` (3) particle
// diameters centred on particle i,
//   eps_i = 1 - Σ_j V(sphere_j ∩ S_i) / V(S_i ∩ fluid),
// the sum over every particle j (i itself included, whole) with the exact
// lens volume of each (overlap_volume.hpp), and V(S_i ∩ fluid) the sampling
// sphere less what lies behind the walls, so that a particle at a wall does
// not count the wall's side as empty fluid. The value is the raw geometric
// one (it may come out at or below 0 in a squeezed packing, and is not
// clipped: clipping belongs to the drag law).
//
// What the walls cut (SamplingRegion), for a sampling sphere centred at x:
// * plane: the half-space on x's side (planes are two-sided): exact.
//   A box container is six planes, so its faces, edges and corners are
//   exact too: the volume of the sphere inside any set of planes is
//   computed in closed form (ball_halfspaces_volume), with the regions
//   behind two or three walls at an edge or corner counted once.
// * bounded plane (a rectangle): treated as its infinite plane when the
//   foot of the perpendicular from x lies on the rectangle, and ignored
//   otherwise. Exact while the sampling sphere does not reach past the
//   rectangle's edge; near an edge it cuts off the fluid beyond the edge.
// * solid box (particles outside): exact; its volume inside the sampling
//   sphere (and on the fluid side of the planes) is subtracted.
// * cylinder: approximated by the plane tangent to the mantle at the point
//   nearest x (an open tube's rims are ignored, as for contacts). Inside a
//   drum of radius R_c the curved sliver between the mantle and that plane
//   counts as fluid: about π ρ⁴ / (8 R_c) for a sampling sphere whose cut
//   disk has radius ρ, i.e. 1.5 % of the truncated sampling volume for a
//   particle touching the mantle of a drum of radius 10 d, 0.3 % at 50 d.
//   Outside a solid cylinder the same sliver is cut off instead.
// Particles whose centre lies beyond a plane that cuts S_i (the far side
// of a two-sided plane or a cylinder's tangent plane) or inside a solid
// box are not counted: they belong to the region that was cut away. A
// particle on the fluid side that overlaps a wall (by its contact overlap)
// is counted whole: its volume behind the wall is of the order of the
// contact overlap and is neglected.
//
// Limits: at most kMaxSamplingPlanes planes (the nearest ones) and
// kMaxSamplingObstacles solid boxes cut one sampling sphere; two solid
// boxes that overlap each other inside a sampling sphere have their common
// part subtracted twice. Triangle-mesh walls do not truncate the sphere.
//
// Results are independent of the thread count: each particle sums its own
// neighbours in a fixed order (bins in z, y, x order, each bin's particles
// in sorted order) and writes only its own value.
#include <vector>

#include "coupling/overlap_volume.hpp"
#include "coupling/particle_bins.hpp"
#include "core/device_array.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct VoidFractionSettings {
  // Sampling sphere diameter over particle diameter (He et al.: 3).
  double sampling_ratio = 3.0;
  // Cut the sampling sphere at the walls; false samples the whole sphere
  // (and counts every particle in it), as if there were no walls.
  bool truncate_at_walls = true;
};

constexpr int kMaxSamplingPlanes = 8;
constexpr int kMaxSamplingObstacles = 4;

// The fluid part of a sampling sphere: the half-spaces of the walls that cut
// it, relative to its centre, and the solid boxes that reach into it.
struct SamplingRegion {
  HalfSpace planes[kMaxSamplingPlanes];  // {y : n·(y - centre) <= h}
  int n_planes = 0;
  Vec3 obstacle_lo[kMaxSamplingObstacles], obstacle_hi[kMaxSamplingObstacles];
  int n_obstacles = 0;

  // Adds a cutting plane; when full, keeps the nearest ones.
  WINNOW_HD_INLINE void add_plane(Vec3 n, double h) {
    if (n_planes < kMaxSamplingPlanes) {
      planes[n_planes].n = n;
      planes[n_planes].h = h;
      ++n_planes;
      return;
    }
    int far = 0;
    for (int k = 1; k < n_planes; ++k)
      if (planes[k].h > planes[far].h) far = k;
    if (h < planes[far].h) {
      planes[far].n = n;
      planes[far].h = h;
    }
  }

  // Whether a particle centred at y counts towards the sampling sphere
  // centred at `centre`: not beyond a cutting plane, not in a solid box.
  WINNOW_HD_INLINE bool counts(Vec3 centre, Vec3 y) const {
    const Vec3 rel = y - centre;
    for (int k = 0; k < n_planes; ++k)
      if (dot(planes[k].n, rel) > planes[k].h) return false;
    for (int b = 0; b < n_obstacles; ++b) {
      const Vec3 lo = obstacle_lo[b], hi = obstacle_hi[b];
      if (y.x > lo.x && y.x < hi.x && y.y > lo.y && y.y < hi.y && y.z > lo.z && y.z < hi.z) return false;
    }
    return true;
  }
};

// The walls that cut the sphere of radius R centred at x (see the top of
// this file for what each kind contributes).
WINNOW_HD_INLINE SamplingRegion sampling_region(const Wall* walls, int n_walls, Vec3 x, double R) {
  SamplingRegion region;
  for (int w = 0; w < n_walls; ++w) {
    const Wall& wall = walls[w];
    if (wall.kind == WallKind::plane || wall.kind == WallKind::bounded_plane) {
      const Vec3 rel = x - wall.point;
      const double d = dot(rel, wall.normal);
      if (fabs(d) >= R) continue;
      if (wall.kind == WallKind::bounded_plane &&
          (fabs(dot(rel, wall.axis_u)) > wall.half_u || fabs(dot(rel, wall.axis_v)) > wall.half_v))
        continue;
      // The wall lies on the side of -sign(d) normal; the plane is two-sided.
      region.add_plane(d < 0.0 ? wall.normal : -wall.normal, fabs(d));
    } else if (wall.kind == WallKind::cylinder) {
      const Vec3 rel = x - wall.point;
      const double a = dot(rel, wall.normal);
      if (wall.half_length > 0.0 && fabs(a) > wall.half_length) continue;
      const Vec3 radial = rel - a * wall.normal;
      const double rho = norm(radial);
      Vec3 out;  // unit, from the axis through x
      if (rho > 0.0) {
        out = (1.0 / rho) * radial;
      } else {
        const Vec3 t = fabs(wall.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
        out = cross(wall.normal, t);
        out = (1.0 / norm(out)) * out;
      }
      // Inside: the mantle lies outwards at wall.radius - rho; outside: towards the axis at rho - wall.radius.
      const double h = wall.inside ? wall.radius - rho : rho - wall.radius;
      if (h >= R) continue;
      region.add_plane(wall.inside ? out : -out, h);
    } else if (wall.kind == WallKind::box_obstacle) {
      const Vec3 c{x.x < wall.lo.x ? wall.lo.x : (x.x > wall.hi.x ? wall.hi.x : x.x),
                   x.y < wall.lo.y ? wall.lo.y : (x.y > wall.hi.y ? wall.hi.y : x.y),
                   x.z < wall.lo.z ? wall.lo.z : (x.z > wall.hi.z ? wall.hi.z : x.z)};
      if (norm2(x - c) >= R * R || region.n_obstacles >= kMaxSamplingObstacles) continue;
      region.obstacle_lo[region.n_obstacles] = wall.lo;
      region.obstacle_hi[region.n_obstacles] = wall.hi;
      ++region.n_obstacles;
    }
  }
  return region;
}

// Volume of the sphere of radius R centred at x on the fluid side of
// `region`: V(S ∩ planes) - Σ_boxes V(S ∩ planes ∩ box), exact.
WINNOW_HD_INLINE double sampling_fluid_volume(const SamplingRegion& region, Vec3 x, double R) {
  if (region.n_planes == 0 && region.n_obstacles == 0) return sphere_volume(R);
  HalfSpace hs[kMaxSamplingPlanes + 6];
  for (int k = 0; k < region.n_planes; ++k) hs[k] = region.planes[k];
  double v = ball_halfspaces_volume(R, hs, region.n_planes);
  for (int b = 0; b < region.n_obstacles; ++b) {
    const Vec3 lo = region.obstacle_lo[b], hi = region.obstacle_hi[b];
    HalfSpace* f = hs + region.n_planes;
    f[0] = {{1, 0, 0}, hi.x - x.x};
    f[1] = {{-1, 0, 0}, x.x - lo.x};
    f[2] = {{0, 1, 0}, hi.y - x.y};
    f[3] = {{0, -1, 0}, x.y - lo.y};
    f[4] = {{0, 0, 1}, hi.z - x.z};
    f[5] = {{0, 0, -1}, x.z - lo.z};
    v -= ball_halfspaces_volume(R, hs, region.n_planes + 6);
  }
  return v > 0.0 ? v : 0.0;
}
static_assert(kMaxSamplingPlanes + 6 <= kMaxBallHalfSpaces, "a sampling sphere's planes and one box must fit");

// Writes eps[index] for every particle binned in `bins` (kernel memory, one
// double per particle, indexed like the arrays the bins were built from).
// `walls` (kernel memory, n_walls of them, where they are now) truncate the
// sampling spheres unless settings say otherwise. The bins may be of any
// side; the periodic box they were built with gives the images.
void compute_particle_void_fraction(const ParticleBins& bins, const Wall* walls, int n_walls,
                                    const VoidFractionSettings& settings, double* eps);

// Bins the particles (bins of the largest particle diameter) and computes
// every particle's void fraction.
class ParticleVoidFraction {
 public:
  // Throws std::invalid_argument unless sampling_ratio is positive and finite.
  explicit ParticleVoidFraction(const VoidFractionSettings& settings = {});

  // eps (resized to p.size()) gets particle i's void fraction at index i,
  // in the particles' current order. `walls` as they are now.
  void compute(const Particles& p, const std::vector<Wall>& walls, const PeriodicBox& box, DeviceArray<double>& eps);

  const VoidFractionSettings& settings() const { return settings_; }
  const ParticleBins& bins() const { return bins_; }

 private:
  VoidFractionSettings settings_;
  ParticleBins bins_;
  DeviceArray<Wall> walls_;
};

}  // namespace winnow
