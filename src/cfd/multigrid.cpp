#include "cfd/multigrid.hpp"

#include <stdexcept>

#include "cfd/stencil_kernels.hpp"

namespace winnow::cfd {

namespace {

constexpr std::size_t kCoarsest = 16;  // cells: solved by one thread, lexicographic sweeps
constexpr int kCoarsestSweeps = 8;     // symmetric (forward + backward) sweeps there
constexpr double kJacobiWeight = 0.7;
// Smoothing sweeps before and after the coarse correction: 2 (V(2,2)) took
// the 44 x 10 x 120 bed from 17.5 CG iterations to 9 a step, 10% less time;
// 3 gave 7.5 iterations but no further gain.
constexpr int kSweeps = 2;

Box coarsen(const Box& f) {
  Box c = f;
  for (int a = 0; a < 3; ++a) c.m[a] = (f.m[a] + 1) / 2;
  return c;
}

bool can_red_black(const Box& b) {
  for (int a = 0; a < 3; ++a)
    if (b.periodic[a] && b.m[a] > 1 && b.m[a] % 2) return false;
  return true;
}

// A_c = 1/2 P^T A P, P piecewise constant: a coarse row sums its children's
// rows, couplings between two children of one coarse cell fold into the
// diagonal. The 1/2: across a coarse face the Galerkin sum adds the fine
// coefficients A/h of the fine faces making it up, twice the A/(2h) of the
// operator discretised on the coarse cells, so without it the coarse
// correction of smooth errors is half what it should be (the known weakness
// of piecewise-constant aggregation; e.g. Braess 1995, Notay 2010's
// over-correction). Axes of one cell carry no couplings, so the factor is the
// same for every direction.
void galerkin(const StencilView fa, const Box cb, double* diag, double* offx, double* offy, double* offz) {
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t cc) {
    int C[3];
    unpack(cb, cc, C);
    double dg = 0.0, o[3] = {0.0, 0.0, 0.0};
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int f[3] = {2 * C[0] + dx, 2 * C[1] + dy, 2 * C[2] + dz};
          if (f[0] >= fa.box.m[0] || f[1] >= fa.box.m[1] || f[2] >= fa.box.m[2]) continue;
          const std::size_t idx = pack(fa.box, f);
          dg += fa.diag[idx];
          // Symmetric storage: each child's + couplings. One to a sibling
          // is in both siblings' rows, so it leaves the diagonal twice.
          for (int a = 0; a < 3; ++a) {
            const double coef = fa.off[2 * a + 1][idx];
            if (coef == 0.0) continue;
            const int nb = (f[a] + 1) % fa.box.m[a];
            if (nb / 2 == C[a]) dg -= 2.0 * coef;
            else o[a] += coef;
          }
        }
    diag[cc] = 0.5 * dg;
    offx[cc] = 0.5 * o[0];
    offy[cc] = 0.5 * o[1];
    offz[cc] = 0.5 * o[2];
  });
}

// One colour of red-black Gauss-Seidel: cells with (i + j + k) % 2 == colour.
void gauss_seidel_colour(const StencilView a, const double* b, double* x, int colour) {
  parallel_for_items(a.box.lines(), std::size_t(a.box.m[0]), [=] WINNOW_HD(std::size_t line) {
    const LineNeighbours n = line_neighbours(a.box, line);
    const int j = int(line % std::size_t(a.box.m[1])), k = int(line / std::size_t(a.box.m[1]));
    for (int i = (colour + j + k) & 1; i < a.box.m[0]; i += 2) {
      const std::size_t c = n.base + std::size_t(i);
      if (a.diag[c] != 0.0) x[c] += (b[c] - row_times(a, x, n, i)) / a.diag[c];
    }
  });
}

void residual(const StencilView a, const double* b, const double* x, double* r) {
  parallel_for_items(a.box.lines(), std::size_t(a.box.m[0]), [=] WINNOW_HD(std::size_t line) {
    const LineNeighbours n = line_neighbours(a.box, line);
    for (int i = 0; i < a.box.m[0]; ++i) r[n.base + i] = b[n.base + i] - row_times(a, x, n, i);
  });
}

void damped_jacobi(const StencilView a, const double* b, double* x, double* r) {
  residual(a, b, x, r);
  const double* d = a.diag;
  parallel_for_light(a.box.size(), [=] WINNOW_HD(std::size_t c) {
    if (d[c] != 0.0) x[c] += kJacobiWeight * r[c] / d[c];
  });
}

// Symmetric lexicographic Gauss-Seidel from x = 0, all in one thread: the
// coarsest level is a handful of cells.
void coarsest_solve(const StencilView a, const double* b, double* x) {
  parallel_for_light(1, [=] WINNOW_HD(std::size_t) {
    const std::size_t n = a.box.size();
    for (std::size_t c = 0; c < n; ++c) x[c] = 0.0;
    for (int sweep = 0; sweep < 2 * kCoarsestSweeps; ++sweep) {
      const bool forward = sweep % 2 == 0;
      for (std::size_t t = 0; t < n; ++t) {
        const std::size_t c = forward ? t : n - 1 - t;
        const std::size_t line = c / std::size_t(a.box.m[0]);
        const LineNeighbours nb = line_neighbours(a.box, line);
        const int i = int(c - nb.base);
        if (a.diag[c] != 0.0) x[c] += (b[c] - row_times(a, x, nb, i)) / a.diag[c];
      }
    }
  });
}

// b_c = sum of the children's r; one coarse x-line per index.
void restrict_sum(const Box fb, const Box cb, const double* r, double* b) {
  // The work of a coarse line: eight fine children a coarse cell.
  parallel_for_items(cb.lines(), 8 * std::size_t(cb.m[0]), [=] WINNOW_HD(std::size_t line) {
    const int J = int(line % std::size_t(cb.m[1])), K = int(line / std::size_t(cb.m[1]));
    double* out = b + line * std::size_t(cb.m[0]);
    for (int I = 0; I < cb.m[0]; ++I) out[I] = 0.0;
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy) {
        const int j = 2 * J + dy, k = 2 * K + dz;
        if (j >= fb.m[1] || k >= fb.m[2]) continue;
        const double* in = r + fb.index(0, j, k);
        for (int i = 0; i < fb.m[0]; ++i) out[i / 2] += in[i];
      }
  });
}

// x_f += x_c of the parent; one fine x-line per index.
void prolong_add(const Box fb, const Box cb, const double* xc, double* x) {
  parallel_for_items(fb.lines(), std::size_t(fb.m[0]), [=] WINNOW_HD(std::size_t line) {
    const int j = int(line % std::size_t(fb.m[1])), k = int(line / std::size_t(fb.m[1]));
    const double* in = xc + cb.index(0, j / 2, k / 2);
    double* out = x + line * std::size_t(fb.m[0]);
    for (int i = 0; i < fb.m[0]; ++i) out[i] += in[i / 2];
  });
}

void zero(std::size_t n, double* x) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { x[i] = 0.0; });
}

// Red then black (or damped Jacobi) kSweeps times, and the mirror image
// after the coarse correction, so the V-cycle is symmetric.
void pre_smooth(const StencilView a, bool red_black, const double* b, double* x, double* scratch) {
  for (int s = 0; s < kSweeps; ++s) {
    if (red_black) {
      gauss_seidel_colour(a, b, x, 0);
      gauss_seidel_colour(a, b, x, 1);
    } else {
      damped_jacobi(a, b, x, scratch);
    }
  }
}

void post_smooth(const StencilView a, bool red_black, const double* b, double* x, double* scratch) {
  for (int s = 0; s < kSweeps; ++s) {
    if (red_black) {
      gauss_seidel_colour(a, b, x, 1);
      gauss_seidel_colour(a, b, x, 0);
    } else {
      damped_jacobi(a, b, x, scratch);
    }
  }
}

}  // namespace

MultigridPreconditioner::MultigridPreconditioner(const GridView& g) {
  Box b = g.cells;
  for (;;) {
    auto level = std::make_unique<Level>();
    level->box = b;
    level->red_black = can_red_black(b);
    level->x.resize(b.size());
    level->b.resize(b.size());
    level->res.resize(b.size());
    if (!levels_.empty()) level->a.resize(b, true);
    levels_.push_back(std::move(level));
    if (b.size() <= kCoarsest || (b.m[0] == 1 && b.m[1] == 1 && b.m[2] == 1)) break;
    b = coarsen(b);
  }
}

MultigridPreconditioner::~MultigridPreconditioner() = default;

void MultigridPreconditioner::setup(const Stencil& fine) {
  if (!fine.symmetric()) throw std::logic_error("cfd multigrid: the matrix must use symmetric storage");
  fine_ = &fine;
  for (std::size_t l = 1; l < levels_.size(); ++l) {
    const Stencil& f = l == 1 ? fine : levels_[l - 1]->a;
    Stencil& c = levels_[l]->a;
    galerkin(f.view(), levels_[l]->box, c.diag(), c.off(1), c.off(3), c.off(5));
  }
}

void MultigridPreconditioner::apply(const double* r, double* z) {
  Level& top = *levels_[0];
  // Level 0 works on r and z directly.
  const StencilView a = fine_->view();
  if (levels_.size() == 1) {
    coarsest_solve(a, r, z);
    return;
  }
  zero(top.box.size(), z);
  pre_smooth(a, top.red_black, r, z, top.res.data());
  residual(a, r, z, top.res.data());
  restrict_sum(top.box, levels_[1]->box, top.res.data(), levels_[1]->b.data());
  cycle(1);
  prolong_add(top.box, levels_[1]->box, levels_[1]->x.data(), z);
  post_smooth(a, top.red_black, r, z, top.res.data());
}

void MultigridPreconditioner::cycle(std::size_t l) {
  Level& lv = *levels_[l];
  const StencilView a = lv.a.view();
  double* x = lv.x.data();
  const double* b = lv.b.data();
  if (l + 1 == levels_.size()) {
    coarsest_solve(a, b, x);
    return;
  }
  zero(lv.box.size(), x);
  pre_smooth(a, lv.red_black, b, x, lv.res.data());
  residual(a, b, x, lv.res.data());
  Level& next = *levels_[l + 1];
  restrict_sum(lv.box, next.box, lv.res.data(), next.b.data());
  cycle(l + 1);
  prolong_add(lv.box, next.box, next.x.data(), x);
  post_smooth(a, lv.red_black, b, x, lv.res.data());
}

}  // namespace winnow::cfd
