#pragma once
// Device-side helpers for seven-point systems (a kernel header: include it
// only from files listed in winnow_kernel_sources).
#include <cstddef>

#include "cfd/stencil.hpp"
#include "core/chunked_sums.hpp"
#include "core/hd.hpp"
#include "core/parallel_for.hpp"

namespace winnow::cfd {

// The neighbours of the cells of one x-line (j, k): absolute indices of the
// first cell's -y, +y, -z, +z neighbours (the cell itself at a non-periodic
// end, where the coefficient is 0).
struct LineNeighbours {
  std::size_t base, ym, yp, zm, zp;
  double has_xm, has_ym, has_zm;  // 1 where a - neighbour exists (symmetric storage), else 0
};

WINNOW_HD_INLINE LineNeighbours line_neighbours(const Box& b, std::size_t line) {
  const int j = int(line % std::size_t(b.m[1])), k = int(line / std::size_t(b.m[1]));
  const std::size_t m0 = std::size_t(b.m[0]), plane = m0 * std::size_t(b.m[1]);
  LineNeighbours n;
  n.base = line * m0;
  n.ym = j > 0 ? n.base - m0 : (b.periodic[1] ? n.base + (std::size_t(b.m[1]) - 1) * m0 : n.base);
  n.yp = j + 1 < b.m[1] ? n.base + m0 : (b.periodic[1] ? n.base - (std::size_t(b.m[1]) - 1) * m0 : n.base);
  n.zm = k > 0 ? n.base - plane : (b.periodic[2] ? n.base + (std::size_t(b.m[2]) - 1) * plane : n.base);
  n.zp = k + 1 < b.m[2] ? n.base + plane : (b.periodic[2] ? n.base - (std::size_t(b.m[2]) - 1) * plane : n.base);
  n.has_xm = b.periodic[0] ? 1.0 : 0.0;
  n.has_ym = j > 0 || b.periodic[1] ? 1.0 : 0.0;
  n.has_zm = k > 0 || b.periodic[2] ? 1.0 : 0.0;
  return n;
}

// Index of the -x / +x neighbour of cell i of a line starting at base.
WINNOW_HD_INLINE std::size_t x_minus(const Box& b, std::size_t base, int i) {
  return i > 0 ? base + i - 1 : (b.periodic[0] ? base + std::size_t(b.m[0]) - 1 : base);
}
WINNOW_HD_INLINE std::size_t x_plus(const Box& b, std::size_t base, int i) {
  return i + 1 < b.m[0] ? base + i + 1 : (b.periodic[0] ? base : base + i);
}

// (A x)_P for cell i of the line with neighbours n.
WINNOW_HD_INLINE double row_times(const StencilView& A, const double* x, const LineNeighbours& n, int i) {
  const std::size_t c = n.base + std::size_t(i);
  if (A.symmetric) {
    // The - couplings are the - neighbours' + couplings; where there is no
    // - neighbour the index is the cell itself and a 0/1 mask drops the term
    // (no branch in the inner loop).
    const double *ox = A.off[1], *oy = A.off[3], *oz = A.off[5];
    const std::size_t xm = x_minus(A.box, n.base, i), ym = n.ym + i, zm = n.zm + i;
    const double mx = (i > 0 || n.has_xm) ? 1.0 : 0.0;
    return A.diag[c] * x[c] - ox[c] * x[x_plus(A.box, n.base, i)] - oy[c] * x[n.yp + i] - oz[c] * x[n.zp + i] -
           mx * ox[xm] * x[xm] - n.has_ym * oy[ym] * x[ym] - n.has_zm * oz[zm] * x[zm];
  }
  return A.diag[c] * x[c] - A.off[0][c] * x[x_minus(A.box, n.base, i)] - A.off[1][c] * x[x_plus(A.box, n.base, i)] -
         A.off[2][c] * x[n.ym + i] - A.off[3][c] * x[n.yp + i] - A.off[4][c] * x[n.zm + i] -
         A.off[5][c] * x[n.zp + i];
}

}  // namespace winnow::cfd
