#pragma once
// Exact volumes of sphere intersections, for the void fractions of the
// coupling (He et al. 2020, Eq. 10: the volume of each particle inside a
// sampling sphere, and the sampling sphere's volume on the fluid side of the
// walls). Plain host/device functions: no exceptions, no allocation, fixed
// small local arrays, usable inside kernels on both back ends.
//
// * sphere_sphere_overlap_volume: the lens of two spheres, all cases.
// * spherical_cap_volume / sphere_halfspace_volume: a sphere cut by a plane.
// * ball_halfspaces_volume: a ball intersected with up to
//   kMaxBallHalfSpaces half-spaces (a convex polyhedron, bounded or not),
//   exact in closed form for any number of planes at any angles: box
//   corners and edges, inclined hopper walls, narrow channels.
//
// How ball_halfspaces_volume works. A half-space that keeps the ball's
// centre is written as the ball minus the region beyond its plane, so by
// inclusion-exclusion the result is a signed sum of volumes of
// B = ball ∩ {a_k·x >= d_k, k in S} (all d_k >= 0: regions away from the
// centre), skipping sets in which two of the regions are disjoint. Each B is
// convex, and its volume follows from the divergence theorem with the field
// x/3 (origin at the ball's centre): V = (R·A_sphere - Σ_k d_k A_k) / 3,
// where A_k is the area of B's flat face on plane k (a disk cut by the other
// planes' traces: disk ∩ convex polygon, closed form) and A_sphere the area
// of B's part of the sphere: an intersection of spherical caps no larger
// than a hemisphere, bounded by arcs of their circles, whose area is a sum
// over those arcs of closed-form spherical triangles and cap sectors (see
// cap_intersection_area).
#include <cmath>

#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

namespace overlap_detail {
constexpr double pi = 3.14159265358979323846;
constexpr double two_pi = 2.0 * pi;
}  // namespace overlap_detail

WINNOW_HD_INLINE double sphere_volume(double r) { return 4.0 / 3.0 * overlap_detail::pi * r * r * r; }

// Volume common to two spheres of radii R and r whose centres are d apart:
// 0 when apart or touching (d >= R + r), the smaller sphere's volume when it
// lies inside the other (d <= |R - r|), else the lens
//   V = π (R + r - d)² (d² + 2d(R + r) - 3(R - r)²) / (12 d)
// (E. W. Weisstein, "Sphere-Sphere Intersection", MathWorld, Eq. 16; the
// two limits meet it continuously).
WINNOW_HD_INLINE double sphere_sphere_overlap_volume(double R, double r, double d) {
  if (d >= R + r) return 0.0;
  const double diff = R - r;
  if (d <= fabs(diff)) return sphere_volume(R < r ? R : r);
  const double s = R + r - d;
  return overlap_detail::pi * s * s * (d * d + 2.0 * d * (R + r) - 3.0 * diff * diff) / (12.0 * d);
}

// Volume of the part of a sphere of radius R beyond a plane at signed
// distance h from its centre (the side away from the centre when h > 0):
// the cap of height t = R - h, V = π t² (3R - t) / 3 = π (R - h)² (2R + h) / 3
// (Weisstein, "Spherical Cap", MathWorld). 0 for h >= R, the whole sphere
// for h <= -R; h < 0 gives the larger part.
WINNOW_HD_INLINE double spherical_cap_volume(double R, double h) {
  if (h >= R) return 0.0;
  if (h <= -R) return sphere_volume(R);
  const double t = R - h;
  return overlap_detail::pi * t * t * (2.0 * R + h) / 3.0;
}

// Volume of the part of a sphere of radius R inside a half-space whose
// boundary plane is at signed distance s from the centre, s > 0 when the
// centre is inside: the cap beyond the plane as seen from outside.
WINNOW_HD_INLINE double sphere_halfspace_volume(double R, double s) { return spherical_cap_volume(R, -s); }

// The half-space {x : n·(x - c) <= h} around a ball centred at c (n unit).
struct HalfSpace {
  Vec3 n;
  double h = 0.0;
};

// Most half-spaces ball_halfspaces_volume takes; further ones are ignored
// (callers stay below it).
constexpr int kMaxBallHalfSpaces = 16;

namespace overlap_detail {

struct Vec2 {
  double x, y;
};
WINNOW_HD_INLINE double cross2(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
WINNOW_HD_INLINE double dot2(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
WINNOW_HD_INLINE double clamp1(double v) { return v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v); }

// Below this length of the in-plane part of a unit normal two planes count
// as parallel (the constraint is then all or nothing).
constexpr double parallel_eps = 1e-12;

// Orthonormal e1, e2 with (e1, e2, a) right-handed (a unit).
WINNOW_HD_INLINE void basis(Vec3 a, Vec3& e1, Vec3& e2) {
  const Vec3 t = fabs(a.x) < 0.6 ? Vec3{1, 0, 0} : (fabs(a.y) < 0.6 ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
  e1 = t - dot(t, a) * a;
  e1 = (1.0 / norm(e1)) * e1;
  e2 = cross(a, e1);
}

// Signed area of the sector of disk(0, r) between directions u and v.
WINNOW_HD_INLINE double sector(Vec2 u, Vec2 v, double r) {
  return 0.5 * r * r * atan2(cross2(u, v), dot2(u, v));
}
// Signed area of disk(0, r) ∩ triangle(0, a, b): the triangle where the
// edge ab runs inside the circle, sectors where it runs outside. Summed over
// a polygon's edges it gives the area of disk ∩ polygon.
WINNOW_HD_INLINE double disk_triangle_area(Vec2 a, Vec2 b, double r) {
  const Vec2 d{b.x - a.x, b.y - a.y};
  const double A = dot2(d, d);
  if (A == 0.0) return 0.0;
  const double B = dot2(a, d), C = dot2(a, a) - r * r;
  const double disc = B * B - A * C;
  if (disc <= 0.0) return sector(a, b, r);  // the line misses the circle
  const double s = sqrt(disc);
  double t1 = (-B - s) / A, t2 = (-B + s) / A;
  if (t2 <= 0.0 || t1 >= 1.0) return sector(a, b, r);  // the segment lies outside
  t1 = t1 > 0.0 ? t1 : 0.0;
  t2 = t2 < 1.0 ? t2 : 1.0;
  const Vec2 p1{a.x + t1 * d.x, a.y + t1 * d.y}, p2{a.x + t2 * d.x, a.y + t2 * d.y};
  return sector(a, p1, r) + 0.5 * cross2(p1, p2) + sector(p2, b, r);
}

// Area of the face of B = ball(R) ∩ {a_l·x >= d_l} on plane k: the disk of
// radius sqrt(R² - d_k²) about the foot d_k a_k, cut by the other planes.
WINNOW_HD_INLINE double face_area(double R, const Vec3* a, const double* d, int m, int k) {
  const double r = sqrt(fmax(R * R - d[k] * d[k], 0.0));
  if (r == 0.0) return 0.0;
  Vec3 e1, e2;
  basis(a[k], e1, e2);
  constexpr int cap = kMaxBallHalfSpaces + 8;
  Vec2 poly[cap], next[cap];
  const double big = 2.0 * r;  // a square around the disk stands in for the unbounded plane
  poly[0] = {-big, -big};
  poly[1] = {big, -big};
  poly[2] = {big, big};
  poly[3] = {-big, big};
  int np = 4;
  for (int l = 0; l < m; ++l) {
    if (l == k) continue;
    // a_l·(d_k a_k + y1 e1 + y2 e2) >= d_l  <=>  g·y >= b
    const Vec2 g{dot(a[l], e1), dot(a[l], e2)};
    const double b = d[l] - d[k] * dot(a[l], a[k]);
    if (sqrt(dot2(g, g)) <= parallel_eps) {
      // Parallel planes: plane k lies wholly inside region l or outside it;
      // of two copies of one plane only the first keeps its face.
      const bool facing = dot(a[l], a[k]) < 0.0;
      if (b > parallel_eps * R || (b >= -parallel_eps * R && (l < k || facing))) return 0.0;
      continue;
    }
    // Sutherland-Hodgman against g·y >= b.
    int nn = 0;
    for (int q = 0; q < np; ++q) {
      const Vec2 p = poly[q], s = poly[(q + 1) % np];
      const double fp = dot2(g, p) - b, fs = dot2(g, s) - b;
      if (fp >= 0.0 && nn < cap) next[nn++] = p;
      if ((fp >= 0.0) != (fs >= 0.0) && nn < cap) {
        const double t = fp / (fp - fs);
        next[nn++] = {p.x + t * (s.x - p.x), p.y + t * (s.y - p.y)};
      }
    }
    np = nn;
    if (np < 3) return 0.0;
    for (int q = 0; q < np; ++q) poly[q] = next[q];
  }
  double area = 0.0;
  for (int q = 0; q < np; ++q) area += disk_triangle_area(poly[q], poly[(q + 1) % np], r);
  return fabs(area);
}

// Arcs of a circle kept so far: [s, e] within [0, 2π].
struct Arc {
  double s, e;
};
constexpr int max_arcs = kMaxBallHalfSpaces + 2;

// Keeps of `arcs` only what lies in [s0, s0 + len] (mod 2π; 0 < len < 2π).
WINNOW_HD_INLINE int clip_arcs(Arc* arcs, int n, double s0, double len) {
  Arc piece[2];
  int np = 1;
  if (s0 + len <= two_pi) {
    piece[0] = {s0, s0 + len};
  } else {
    piece[0] = {s0, two_pi};
    piece[1] = {0.0, s0 + len - two_pi};
    np = 2;
  }
  Arc out[max_arcs];
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int p = 0; p < np; ++p) {
      const double s = piece[p].s > arcs[i].s ? piece[p].s : arcs[i].s;
      const double e = piece[p].e < arcs[i].e ? piece[p].e : arcs[i].e;
      if (e > s && k < max_arcs) out[k++] = {s, e};
    }
  for (int i = 0; i < k; ++i) arcs[i] = out[i];
  return k;
}

// Signed area of the geodesic triangle (a, b, c) on the unit sphere,
// positive when counter-clockwise seen from outside (A. Van Oosterom and
// J. Strackee 1983, IEEE Trans. Biomed. Eng. 30, 125).
WINNOW_HD_INLINE double geodesic_triangle_area(Vec3 a, Vec3 b, Vec3 c) {
  return 2.0 * atan2(dot(a, cross(b, c)), 1.0 + dot(a, b) + dot(b, c) + dot(c, a));
}

// Area on the unit sphere of the intersection of the caps {ω : a_k·ω >= c_k},
// 0 <= c_k < 1 (each at most a hemisphere). The intersection is convex and
// lies in cap 0; its boundary is made of arcs of the caps' circles (the
// parts of each circle inside all other caps), walked in increasing angle
// about each cap's axis, which keeps the region on the left. The area is a
// sum over those arcs alone, with no corner terms (so corners where three
// or more circles meet need no care): for an arc of circle k from P to Q,
// the fan triangle (O, P, Q) from O = a_0 plus the segment between the arc
// and the geodesic PQ, which is the cap's sector θ (1 - c_k) less the
// triangle (a_k, P, Q). Arcs are split into pieces of at most π/2, so that
// no geodesic joins antipodal points.
WINNOW_HD_INLINE double cap_intersection_area(const Vec3* a, const double* c, int m) {
  double area = 0.0;
  bool any = false;
  const Vec3 o = a[0];
  for (int k = 0; k < m; ++k) {
    const double rho = sqrt(fmax(1.0 - c[k] * c[k], 0.0));
    if (rho == 0.0) continue;
    Vec3 e1, e2;
    basis(a[k], e1, e2);
    Arc arcs[max_arcs];
    arcs[0] = {0.0, two_pi};
    int n = 1;
    for (int l = 0; l < m && n > 0; ++l) {
      if (l == k) continue;
      // a_l·(c_k a_k + rho (cos φ e1 + sin φ e2)) >= c_l
      const double A = dot(a[l], e1), B = dot(a[l], e2);
      const double g = sqrt(A * A + B * B);
      const double rhs = c[l] - c[k] * dot(a[l], a[k]);
      if (g <= parallel_eps) {
        // Parallel circles: all or nothing. Of two copies of one plane only
        // the first keeps its circle; opposite hemispheres meet in a line.
        const bool facing = dot(a[l], a[k]) < 0.0;
        if (rhs > parallel_eps || (rhs >= -parallel_eps && (l < k || facing))) n = 0;
        continue;
      }
      const double q = rhs / (rho * g);
      if (q <= -1.0) continue;
      if (q >= 1.0) {
        n = 0;
        continue;
      }
      const double delta = acos(q);
      double s0 = atan2(B, A) - delta;
      while (s0 < 0.0) s0 += two_pi;
      while (s0 >= two_pi) s0 -= two_pi;
      n = clip_arcs(arcs, n, s0, 2.0 * delta);
    }
    for (int i = 0; i < n; ++i) {
      any = true;
      const double len = arcs[i].e - arcs[i].s;
      const int pieces = 1 + int(len / (0.5 * pi));
      const double step = len / pieces;
      Vec3 p = c[k] * a[k] + rho * (cos(arcs[i].s) * e1 + sin(arcs[i].s) * e2);
      for (int q = 1; q <= pieces; ++q) {
        const double phi = q == pieces ? arcs[i].e : arcs[i].s + q * step;
        const Vec3 r = c[k] * a[k] + rho * (cos(phi) * e1 + sin(phi) * e2);
        area += geodesic_triangle_area(o, p, r) + step * (1.0 - c[k]) - geodesic_triangle_area(a[k], p, r);
        p = r;
      }
    }
  }
  if (!any) return 0.0;
  return area > 0.0 ? area : 0.0;
}

// Two regions beyond planes (unit normals a, b; distances da, db from the
// centre, both >= 0) meet inside the ball iff their caps on the sphere do:
// the angle between the normals is below the sum of the caps' angular radii.
WINNOW_HD_INLINE bool beyond_regions_meet(double R, Vec3 a, double da, Vec3 b, double db) {
  return acos(clamp1(dot(a, b))) < acos(clamp1(da / R)) + acos(clamp1(db / R));
}

}  // namespace overlap_detail

// Volume of ball(R) ∩ {x : a_k·x >= d_k for all k < m}, the centre at the
// origin, a_k unit, 0 <= d_k (regions away from the centre; a plane with
// d_k >= R leaves nothing). m = 0 gives the ball.
WINNOW_HD_INLINE double ball_beyond_planes_volume(double R, const Vec3* a, const double* d, int m) {
  using namespace overlap_detail;
  if (m > kMaxBallHalfSpaces) m = kMaxBallHalfSpaces;
  for (int k = 0; k < m; ++k)
    if (d[k] >= R) return 0.0;
  if (m == 0) return sphere_volume(R);
  if (m == 1) return spherical_cap_volume(R, d[0]);
  double c[kMaxBallHalfSpaces];
  for (int k = 0; k < m; ++k) c[k] = d[k] / R;
  const double omega = cap_intersection_area(a, c, m);
  if (omega == 0.0) return 0.0;
  double faces = 0.0;
  for (int k = 0; k < m; ++k)
    if (d[k] > 0.0) faces += d[k] * face_area(R, a, d, m, k);
  const double v = (R * R * R * omega - faces) / 3.0;
  return v > 0.0 ? v : 0.0;
}

// Volume of the ball of radius R centred at c intersected with the
// half-spaces {x : n_k·(x - c) <= h_k} (n_k unit, any sign of h_k; the
// centre need not be inside). Exact (see the top of this file). The work
// grows as 2^(number of planes cutting the ball on the centre's side), less
// the sets that contain two disjoint regions: a box corner (three planes)
// costs seven convex pieces.
WINNOW_HD_INLINE double ball_halfspaces_volume(double R, const HalfSpace* hs, int m) {
  using namespace overlap_detail;
  if (m > kMaxBallHalfSpaces) m = kMaxBallHalfSpaces;
  // Half-spaces with one normal (to rounding) are one: the tighter.
  Vec3 un[kMaxBallHalfSpaces];
  double uh[kMaxBallHalfSpaces];
  int nu = 0;
  for (int k = 0; k < m; ++k) {
    int same = -1;
    for (int q = 0; q < nu && same < 0; ++q)
      if (norm(cross(un[q], hs[k].n)) <= parallel_eps && dot(un[q], hs[k].n) > 0.0) same = q;
    if (same < 0) {
      un[nu] = hs[k].n;
      uh[nu] = hs[k].h;
      ++nu;
    } else if (hs[k].h < uh[same]) {
      uh[same] = hs[k].h;
    }
  }
  // Regions beyond planes: first those that must be kept (the centre is
  // outside that half-space), then the ones cut off (the centre inside).
  Vec3 a[kMaxBallHalfSpaces];
  double d[kMaxBallHalfSpaces];
  int n_keep = 0;
  for (int k = 0; k < nu; ++k) {
    if (uh[k] <= -R) return 0.0;
    if (uh[k] < 0.0) {
      a[n_keep] = -un[k];
      d[n_keep] = -uh[k];
      ++n_keep;
    }
  }
  int n_all = n_keep;
  for (int k = 0; k < nu; ++k) {
    if (uh[k] >= 0.0 && uh[k] < R) {
      a[n_all] = un[k];
      d[n_all] = uh[k];
      ++n_all;
    }
  }
  const int n_cut = n_all - n_keep;
  // meets[p]: bit q set when regions p and q overlap inside the ball.
  unsigned meets[kMaxBallHalfSpaces];
  for (int p = 0; p < n_all; ++p) {
    meets[p] = 0u;
    for (int q = 0; q < n_all; ++q)
      if (q == p || beyond_regions_meet(R, a[p], d[p], a[q], d[q])) meets[p] |= 1u << q;
  }
  const unsigned keep_mask = (1u << n_keep) - 1u;
  for (int p = 0; p < n_keep; ++p)
    if ((meets[p] & keep_mask) != keep_mask) return 0.0;
  Vec3 sa[kMaxBallHalfSpaces];
  double sd[kMaxBallHalfSpaces];
  for (int p = 0; p < n_keep; ++p) {
    sa[p] = a[p];
    sd[p] = d[p];
  }
  double total = 0.0;
  for (unsigned t = 0; t < (1u << n_cut); ++t) {
    const unsigned set = keep_mask | (t << n_keep);
    bool disjoint = false;
    int ns = n_keep;
    for (int q = n_keep; q < n_all && !disjoint; ++q) {
      if (!(set & (1u << q))) continue;
      if ((meets[q] & set) != set) disjoint = true;
      sa[ns] = a[q];
      sd[ns] = d[q];
      ++ns;
    }
    if (disjoint) continue;
    const double v = ball_beyond_planes_volume(R, sa, sd, ns);
    total += (ns - n_keep) % 2 ? -v : v;
  }
  return total > 0.0 ? total : 0.0;
}

}  // namespace winnow
