#pragma once
// Arithmetic that rounds the same way on every back end and at every call
// site. nvcc fuses a multiply and an add into one FMA where it sees fit
// (-fmad=true, its default), and may decide differently in two kernels that
// inline the same expression; g++ on x86-64 without -mfma never fuses. Two
// passes that must agree on a comparison (count-then-fill) and a GPU result
// that must match the CPU's use these: each product is rounded on its own
// (__dmul_rn, __dadd_rn cannot be contracted), which is exactly what the
// host computes with plain operators.
#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

WINNOW_HD_INLINE double exact_mul(double a, double b) {
#if defined(__CUDA_ARCH__)
  return __dmul_rn(a, b);
#else
  return a * b;
#endif
}

WINNOW_HD_INLINE double exact_add(double a, double b) {
#if defined(__CUDA_ARCH__)
  return __dadd_rn(a, b);
#else
  return a + b;
#endif
}

// |d|^2 as ((dx dx + dy dy) + dz dz), each product and sum rounded once.
WINNOW_HD_INLINE double exact_norm2(Vec3 d) {
  return exact_add(exact_add(exact_mul(d.x, d.x), exact_mul(d.y, d.y)), exact_mul(d.z, d.z));
}

// Squared distance |q - p|^2, evaluated the same way wherever it is used.
WINNOW_HD_INLINE double exact_distance2(Vec3 q, Vec3 p) { return exact_norm2(q - p); }

}  // namespace winnow
