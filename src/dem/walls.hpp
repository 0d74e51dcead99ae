#pragma once
// Analytic walls: infinite planes, bounded (rectangular) planes, solid
// axis-aligned boxes and cylinders (particles inside or outside). A box
// container is six infinite planes (see the case reader). Each wall has its own material; wall contacts use the same contact
// law with the wall as a partner of infinite radius and mass.
#include <vector>

#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/rigid_motion.hpp"

namespace winnow {

enum class WallKind : int { plane = 0, bounded_plane = 1, box_obstacle = 2, cylinder = 3 };

struct Wall {
  WallKind kind = WallKind::plane;
  int material = 0;
  Vec3 point;    // plane: any point; bounded plane: centre of the rectangle
  Vec3 normal;   // unit normal (planes)
  Vec3 axis_u, axis_v;  // bounded plane: unit in-plane axes
  double half_u = 0.0, half_v = 0.0;  // bounded plane: half side lengths
  Vec3 lo, hi;   // box obstacle: corners
  // cylinder: axis through `point` along unit `normal`, radius, half length
  // (0 = infinite; an open tube, the rims do not touch), particles inside or out.
  double radius = 0.0, half_length = 0.0;
  bool inside = true;
  // Prescribed motion (rigid_motion.hpp): translation and rotation about an
  // axis through motion.pivot. The geometry above is where the wall is now;
  // place_wall() computes it from the wall at t = 0. A cylinder turning about
  // its own axis (a rotating drum) keeps its shape; only its surface moves.
  RigidMotion motion;
  Vec3 pivot_now;  // motion.pivot at the current time
};

// Velocity of the wall's surface at point q, and its angular velocity.
WINNOW_HD_INLINE Vec3 wall_surface_velocity(const Wall& w, Vec3 q) {
  return rigid_velocity(w.motion.velocity, w.motion.omega, w.pivot_now, q);
}
WINNOW_HD_INLINE Vec3 wall_angular_velocity(const Wall& w) { return w.motion.omega; }

// The wall `initial` (its geometry at t = 0) at time t. Solid boxes are
// axis-aligned and may only translate (the case reader refuses rotation).
inline Wall place_wall(const Wall& initial, double t) {
  Wall w = initial;
  const Pose pose = pose_at(initial.motion, t);
  w.pivot_now = pose.pivot;
  w.point = pose.to_world(initial.point);
  w.normal = pose.rotation * initial.normal;
  w.axis_u = pose.rotation * initial.axis_u;
  w.axis_v = pose.rotation * initial.axis_v;
  const Vec3 shift = pose.pivot - pose.pivot0;
  w.lo = initial.lo + shift;
  w.hi = initial.hi + shift;
  return w;
}

// The six faces of the axis-aligned box [lo, hi] as infinite planes (a
// container: particles inside), moving together with `motion`.
inline std::vector<Wall> box_planes(Vec3 lo, Vec3 hi, int material, const RigidMotion& motion = {}) {
  std::vector<Wall> planes;
  const Vec3 normals[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int d = 0; d < 3; ++d)
    for (const Vec3& p : {lo, hi}) {
      Wall w;
      w.kind = WallKind::plane;
      w.material = material;
      w.point = p;
      w.normal = normals[d];
      w.motion = motion;
      planes.push_back(w);
    }
  return planes;
}

// Sphere against a cylinder's mantle, treated like a plane at the contact
// point (R* = particle radius, as LIGGGHTS does for its primitive walls).
WINNOW_HD_INLINE bool cylinder_contact(const Wall& w, Vec3 x, double r, Vec3& n, double& overlap) {
  const Vec3 rel = x - w.point;
  const double a = dot(rel, w.normal);
  if (w.half_length > 0.0 && fabs(a) > w.half_length) return false;
  const Vec3 radial = rel - a * w.normal;
  const double rho = norm(radial);
  if (w.inside) {
    overlap = rho + r - w.radius;
    if (overlap <= 0.0 || rho == 0.0) return false;
    n = (-1.0 / rho) * radial;
    return true;
  }
  overlap = w.radius + r - rho;
  if (overlap <= 0.0) return false;
  if (rho > 0.0) {
    n = (1.0 / rho) * radial;
  } else {  // centre on the axis: push out along any direction normal to it
    const Vec3 t = fabs(w.normal.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    n = cross(w.normal, t);
    n = (1.0 / norm(n)) * n;
  }
  return true;
}

// Contact between a sphere (centre x, radius r) and a wall: unit normal from
// the wall towards the centre and the overlap. Returns false when apart.
WINNOW_HD_INLINE bool wall_contact(const Wall& w, Vec3 x, double r, Vec3& n, double& overlap) {
  if (w.kind == WallKind::cylinder) return cylinder_contact(w, x, r, n, overlap);
  if (w.kind == WallKind::plane) {
    // Two-sided: the side the centre is on decides the normal.
    const double d = dot(x - w.point, w.normal);
    const double ad = fabs(d);
    if (ad >= r) return false;
    n = d < 0.0 ? -w.normal : w.normal;
    overlap = r - ad;
    return true;
  }
  Vec3 closest;
  if (w.kind == WallKind::bounded_plane) {
    const Vec3 rel = x - w.point;
    double a = dot(rel, w.axis_u), b = dot(rel, w.axis_v);
    a = a < -w.half_u ? -w.half_u : (a > w.half_u ? w.half_u : a);
    b = b < -w.half_v ? -w.half_v : (b > w.half_v ? w.half_v : b);
    closest = w.point + a * w.axis_u + b * w.axis_v;
  } else {
    closest = {x.x < w.lo.x ? w.lo.x : (x.x > w.hi.x ? w.hi.x : x.x),
               x.y < w.lo.y ? w.lo.y : (x.y > w.hi.y ? w.hi.y : x.y),
               x.z < w.lo.z ? w.lo.z : (x.z > w.hi.z ? w.hi.z : x.z)};
  }
  const Vec3 diff = x - closest;
  const double dist2 = norm2(diff);
  if (dist2 >= r * r) return false;
  const double dist = sqrt(dist2);
  if (dist > 0.0) {
    n = (1.0 / dist) * diff;
    overlap = r - dist;
    return true;
  }
  if (w.kind == WallKind::bounded_plane) {
    n = w.normal;  // centre exactly on the sheet
    overlap = r;
    return true;
  }
  // Centre inside a solid box: push out through the nearest face.
  const double gaps[6] = {x.x - w.lo.x, w.hi.x - x.x, x.y - w.lo.y, w.hi.y - x.y, x.z - w.lo.z, w.hi.z - x.z};
  int face = 0;
  for (int k = 1; k < 6; ++k)
    if (gaps[k] < gaps[face]) face = k;
  const double s = (face % 2 == 0) ? -1.0 : 1.0;
  n = face < 2 ? Vec3{s, 0, 0} : (face < 4 ? Vec3{0, s, 0} : Vec3{0, 0, s});
  overlap = r + gaps[face];
  return true;
}

}  // namespace winnow
