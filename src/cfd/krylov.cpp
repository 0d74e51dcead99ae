// Conjugate gradients and BiCGStab on seven-point systems; all loops go
// through parallel_for, all sums through fixed chunks (core/chunked_sums.hpp).
#include "cfd/krylov.hpp"

#include <cmath>

#include "cfd/stencil_kernels.hpp"

namespace winnow::cfd {

void KrylovWorkspace::resize(std::size_t n) {
  for (DeviceArray<double>* a : {&r, &z, &p, &q, &s, &t, &y, &r0}) a->resize(n);
}

namespace {

// r = b - A x.
void residual(const StencilView a, const double* b, const double* x, double* r) {
  parallel_for_items(a.box.lines(), std::size_t(a.box.m[0]), [=] WINNOW_HD(std::size_t line) {
    const LineNeighbours n = line_neighbours(a.box, line);
    for (int i = 0; i < a.box.m[0]; ++i) r[n.base + i] = b[n.base + i] - row_times(a, x, n, i);
  });
}

// One pass over the cells, line by line in the dot products' chunks
// (line_chunks; within a chunk, cells in index order), with `count` sums per
// chunk: f(n, i, acc) updates cell n.base + i of the line with neighbours n
// and adds its terms to acc[0..count). Every sum of this file is such a
// pass (dot() too), so a sum fused into another pass is the same bits as a
// separate dot() of the values stored; fusing passes changes only how often
// memory is walked and how many kernels and host reads an iteration needs.
template <int count, class F>
void fused_pass(const Box& box, ChunkSums& sums, double* out, F f) {
  static_assert(count >= 1 && count <= ChunkSums::kMaxSums, "fused_pass: 1 to kMaxSums sums");
  const Chunking ch = line_chunks(box);
  const int m0 = box.m[0];
  sums.prepare(ch.chunks);
  double* slot = sums.slots();
  parallel_for_items(ch.chunks, ch.items_per_chunk * std::size_t(m0), [=] WINNOW_HD(std::size_t c) {
    double acc[count];
    for (int k = 0; k < count; ++k) acc[k] = 0.0;
    for (std::size_t line = ch.first(c); line < ch.last(c); ++line) {
      const LineNeighbours n = line_neighbours(box, line);
      for (int i = 0; i < m0; ++i) f(n, i, acc);
    }
    for (int k = 0; k < count; ++k) slot[c * ChunkSums::kMaxSums + k] = acc[k];
  });
  sums.finish(out, count);
}

// q = A p; returns w . q (w = p for CG, r0 for BiCGStab).
double apply_dot(const StencilView a, const double* p, double* q, const double* w, ChunkSums& sums) {
  double out = 0.0;
  fused_pass<1>(a.box, sums, &out, [=] WINNOW_HD(const LineNeighbours& n, int i, double* acc) {
    const double v = row_times(a, p, n, i);
    q[n.base + i] = v;
    acc[0] += w[n.base + i] * v;
  });
  return out;
}

// x += alpha p; r -= alpha q; returns r . r.
double update_cg(const Box& box, double alpha, const double* p, const double* q, double* x, double* r,
                 ChunkSums& sums) {
  double out = 0.0;
  fused_pass<1>(box, sums, &out, [=] WINNOW_HD(const LineNeighbours& n, int i, double* acc) {
    const std::size_t c = n.base + std::size_t(i);
    x[c] += alpha * p[c];
    r[c] -= alpha * q[c];
    acc[0] += r[c] * r[c];
  });
  return out;
}

// y = x + beta y (CG direction update).
void xpby(std::size_t n, const double* x, double beta, double* y) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { y[i] = x[i] + beta * y[i]; });
}

void add_constant(std::size_t n, double c, double* x) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { x[i] += c; });
}

void fill(std::size_t n, double v, double* x) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { x[i] = v; });
}

void copy(std::size_t n, const double* x, double* y) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { y[i] = x[i]; });
}


}  // namespace

double dot(const Box& box, const double* a, const double* b, ChunkSums& sums) {
  double out = 0.0;
  fused_pass<1>(box, sums, &out, [=] WINNOW_HD(const LineNeighbours& n, int i, double* acc) {
    acc[0] += a[n.base + i] * b[n.base + i];
  });
  return out;
}

double mean(const Box& box, const double* a, ChunkSums& sums) {
  double out = 0.0;
  fused_pass<1>(box, sums, &out, [=] WINNOW_HD(const LineNeighbours& n, int i, double* acc) { acc[0] += a[n.base + i]; });
  return box.size() ? out / double(box.size()) : 0.0;
}

void JacobiPreconditioner::setup(const Stencil& a) {
  inverse_.resize(a.size());
  const double* d = a.view().diag;
  double* inv = inverse_.data();
  parallel_for_light(a.size(), [=] WINNOW_HD(std::size_t i) { inv[i] = 1.0 / d[i]; });
}

void JacobiPreconditioner::apply(const double* r, double* z) {
  const double* inv = inverse_.data();
  parallel_for_light(inverse_.size(), [=] WINNOW_HD(std::size_t i) { z[i] = inv[i] * r[i]; });
}

SolveResult solve_cg(const Stencil& a, double* x, Preconditioner& m, double tolerance, int max_iterations,
                     KrylovWorkspace& ws, bool singular) {
  const StencilView av = a.view();
  const Box& box = av.box;
  const std::size_t n = box.size();
  ws.resize(n);
  SolveResult out;
  double* r = ws.r.data();
  double* z = ws.z.data();
  double* p = ws.p.data();
  double* q = ws.q.data();
  // |b| of the compatible part of b: for a singular A its mean is removed.
  copy(n, a.rhs(), r);
  if (singular) add_constant(n, -mean(box, r, ws.sums), r);
  const double bnorm = std::sqrt(dot(box, r, r, ws.sums));
  if (bnorm == 0.0) {
    fill(n, 0.0, x);
    out.converged = true;
    return out;
  }
  residual(av, a.rhs(), x, r);
  if (singular) add_constant(n, -mean(box, r, ws.sums), r);
  double rr = dot(box, r, r, ws.sums);
  out.residual = std::sqrt(rr) / bnorm;
  if (out.residual <= tolerance) {
    out.converged = true;
  } else {
    m.apply(r, z);
    copy(n, z, p);
    double rz = dot(box, r, z, ws.sums);
    for (int it = 1; it <= max_iterations; ++it) {
      const double pq = apply_dot(av, p, q, p, ws.sums);
      if (!(pq > 0.0)) break;  // breakdown: A or M not positive definite (or a NaN)
      const double alpha = rz / pq;
      rr = update_cg(box, alpha, p, q, x, r, ws.sums);
      out.iterations = it;
      out.residual = std::sqrt(rr) / bnorm;
      if (out.residual <= tolerance) {
        out.converged = true;
        break;
      }
      m.apply(r, z);
      const double rz_new = dot(box, r, z, ws.sums);
      xpby(n, z, rz_new / rz, p);
      rz = rz_new;
    }
  }
  if (singular) add_constant(n, -mean(box, x, ws.sums), x);
  return out;
}

// BiCGStab (van der Vorst 1992) with the Jacobi preconditioner applied on the
// right, in five passes over the cells an iteration: (1) p and y = p / diag;
// (2) v = A y with r0 . v; (3) s = r - alpha v, z = s / diag and s . s;
// (4) t = A z with t . s and t . t; (5) x, r = s - omega t, r . r and r0 . r
// (the next rho). Written as eleven separate passes it gives the same bits
// (fused_pass keeps dot()'s order); fused, it reads each vector fewer times
// and, on the GPU, launches five kernels and reads four sets of sums back
// instead of eleven and six.
SolveResult solve_bicgstab(const Stencil& a, double* x, double tolerance, int max_iterations, KrylovWorkspace& ws) {
  const StencilView av = a.view();
  const Box& box = av.box;
  const std::size_t n = box.size();
  ws.resize(n);
  SolveResult out;
  double *r = ws.r.data(), *r0 = ws.r0.data(), *p = ws.p.data(), *v = ws.q.data(), *y = ws.y.data();
  double *s = ws.s.data(), *t = ws.t.data(), *zz = ws.z.data();
  const double* diag = av.diag;
  const double bnorm = std::sqrt(dot(box, a.rhs(), a.rhs(), ws.sums));
  if (bnorm == 0.0) {
    fill(n, 0.0, x);
    out.converged = true;
    return out;
  }
  residual(av, a.rhs(), x, r);
  // r0 = r, so the first rho (r0 . r) is r . r.
  double rho1 = dot(box, r, r, ws.sums);
  out.residual = std::sqrt(rho1) / bnorm;
  if (out.residual <= tolerance) {
    out.converged = true;
    return out;
  }
  copy(n, r, r0);
  fill(n, 0.0, p);
  fill(n, 0.0, v);
  double rho = 1.0, alpha = 1.0, omega = 1.0;
  for (int it = 1; it <= max_iterations; ++it) {
    if (rho1 == 0.0 || !std::isfinite(rho1)) break;
    const double beta = (rho1 / rho) * (alpha / omega);
    const double om = omega;
    parallel_for_light(n, [=] WINNOW_HD(std::size_t i) {
      p[i] = r[i] + beta * (p[i] - om * v[i]);
      y[i] = p[i] / diag[i];
    });
    const double r0v = apply_dot(av, y, v, r0, ws.sums);
    if (r0v == 0.0 || !std::isfinite(r0v)) break;
    alpha = rho1 / r0v;
    const double al = alpha;
    double ss = 0.0;
    fused_pass<1>(box, ws.sums, &ss, [=] WINNOW_HD(const LineNeighbours& ln, int i, double* acc) {
      const std::size_t c = ln.base + std::size_t(i);
      s[c] = r[c] - al * v[c];
      zz[c] = s[c] / diag[c];
      acc[0] += s[c] * s[c];
    });
    out.iterations = it;
    const double snorm = std::sqrt(ss) / bnorm;
    if (snorm <= tolerance) {
      parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { x[i] += al * y[i]; });
      out.residual = snorm;
      out.converged = true;
      break;
    }
    double ts_tt[2];
    fused_pass<2>(box, ws.sums, ts_tt, [=] WINNOW_HD(const LineNeighbours& ln, int i, double* acc) {
      const std::size_t c = ln.base + std::size_t(i);
      const double tc = row_times(av, zz, ln, i);
      t[c] = tc;
      acc[0] += s[c] * tc;
      acc[1] += tc * tc;
    });
    if (ts_tt[1] == 0.0 || !std::isfinite(ts_tt[1])) break;
    omega = ts_tt[0] / ts_tt[1];
    const double w = omega;
    double rr_r0r[2];
    fused_pass<2>(box, ws.sums, rr_r0r, [=] WINNOW_HD(const LineNeighbours& ln, int i, double* acc) {
      const std::size_t c = ln.base + std::size_t(i);
      x[c] += al * y[c] + w * zz[c];
      r[c] = s[c] - w * t[c];
      acc[0] += r[c] * r[c];
      acc[1] += r0[c] * r[c];
    });
    out.residual = std::sqrt(rr_r0r[0]) / bnorm;
    if (out.residual <= tolerance) {
      out.converged = true;
      break;
    }
    if (omega == 0.0) break;
    rho = rho1;
    rho1 = rr_r0r[1];
  }
  return out;
}

}  // namespace winnow::cfd
