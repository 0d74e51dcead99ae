#pragma once
// 3x3 matrices for kernels on both back ends: rotations, velocity gradients.
#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

struct Mat3 {
  double m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row major, identity by default
};

WINNOW_HD_INLINE Vec3 operator*(const Mat3& a, Vec3 v) {
  return {a.m[0] * v.x + a.m[1] * v.y + a.m[2] * v.z, a.m[3] * v.x + a.m[4] * v.y + a.m[5] * v.z,
          a.m[6] * v.x + a.m[7] * v.y + a.m[8] * v.z};
}
// R^T v: the inverse of a rotation.
WINNOW_HD_INLINE Vec3 transpose_times(const Mat3& a, Vec3 v) {
  return {a.m[0] * v.x + a.m[3] * v.y + a.m[6] * v.z, a.m[1] * v.x + a.m[4] * v.y + a.m[7] * v.z,
          a.m[2] * v.x + a.m[5] * v.y + a.m[8] * v.z};
}

}  // namespace winnow
