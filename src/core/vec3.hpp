#pragma once
// Small 3-vector maths usable in kernels on both back ends.
#include <cmath>

#include "core/hd.hpp"

namespace winnow {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

WINNOW_HD_INLINE Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
WINNOW_HD_INLINE Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
WINNOW_HD_INLINE Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
WINNOW_HD_INLINE Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
WINNOW_HD_INLINE Vec3 operator*(Vec3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
WINNOW_HD_INLINE Vec3& operator+=(Vec3& a, Vec3 b) {
  a.x += b.x; a.y += b.y; a.z += b.z;
  return a;
}
WINNOW_HD_INLINE Vec3& operator-=(Vec3& a, Vec3 b) {
  a.x -= b.x; a.y -= b.y; a.z -= b.z;
  return a;
}
WINNOW_HD_INLINE double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
WINNOW_HD_INLINE Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
WINNOW_HD_INLINE double norm2(Vec3 a) { return dot(a, a); }
WINNOW_HD_INLINE double norm(Vec3 a) { return sqrt(dot(a, a)); }

}  // namespace winnow
