#pragma once
// Prescribed rigid-body motion of a wall or mesh: translation at a constant
// velocity plus rotation at a constant angular velocity about an axis through
// a pivot that travels with the body. The pose is a function of time alone,
// x(t) = pivot + v t + R(omega t) (x0 - pivot), so a restarted run places
// every wall exactly where the uninterrupted run did.
#include "core/hd.hpp"
#include "core/mat3.hpp"
#include "core/vec3.hpp"

namespace winnow {

// Rotation by `angle` (rad) about the unit axis k (Rodrigues' formula).
inline Mat3 rotation_matrix(Vec3 k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  Mat3 r;
  r.m[0] = c + t * k.x * k.x;       r.m[1] = t * k.x * k.y - s * k.z; r.m[2] = t * k.x * k.z + s * k.y;
  r.m[3] = t * k.x * k.y + s * k.z; r.m[4] = c + t * k.y * k.y;       r.m[5] = t * k.y * k.z - s * k.x;
  r.m[6] = t * k.x * k.z - s * k.y; r.m[7] = t * k.y * k.z + s * k.x; r.m[8] = c + t * k.z * k.z;
  return r;
}

struct RigidMotion {
  Vec3 velocity;  // m/s, of the pivot
  Vec3 pivot;     // a point on the rotation axis at t = 0
  Vec3 omega;     // rad/s, angular velocity vector (axis times rate)
  bool moves() const { return norm2(velocity) > 0.0 || norm2(omega) > 0.0; }
  bool rotates() const { return norm2(omega) > 0.0; }
};

// Where the body is at time t: a point x0 of the body at t = 0 is now at
// to_world(x0).
struct Pose {
  Mat3 rotation;
  Vec3 pivot0, pivot;  // the pivot at t = 0 and now
  WINNOW_HD_INLINE Vec3 to_world(Vec3 x0) const { return pivot + rotation * (x0 - pivot0); }
  WINNOW_HD_INLINE Vec3 to_body(Vec3 x) const { return pivot0 + transpose_times(rotation, x - pivot); }
};

inline Pose pose_at(const RigidMotion& m, double t) {
  Pose p;
  p.pivot0 = m.pivot;
  p.pivot = m.pivot + t * m.velocity;
  const double rate = norm(m.omega);
  if (rate > 0.0) p.rotation = rotation_matrix((1.0 / rate) * m.omega, rate * t);
  return p;
}

// Velocity of the body's material point now at x: v + omega x (x - pivot(t)).
WINNOW_HD_INLINE Vec3 rigid_velocity(Vec3 velocity, Vec3 omega, Vec3 pivot_now, Vec3 x) {
  return velocity + cross(omega, x - pivot_now);
}

}  // namespace winnow
