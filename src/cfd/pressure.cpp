#include "cfd/pressure.hpp"

#include "core/parallel_for.hpp"

namespace winnow::cfd {

namespace {

// Face f of axis e of the cells (i, j, k) = ijk on side s (0 lower, 1 upper),
// as an index into the e-face box.
WINNOW_HD_INLINE std::size_t cell_face(const GridView& g, const int ijk[3], int e, int s) {
  int r[3] = {ijk[0], ijk[1], ijk[2]};
  r[e] = s ? ijk[e] + 1 : ijk[e];
  if (g.ax[e].periodic && r[e] == g.ax[e].n) r[e] = 0;
  return pack(g.faces[e], r);
}

// Face area normal to e of the cells at ijk.
WINNOW_HD_INLINE double face_area(const GridView& g, const int ijk[3], int e) {
  const int e1 = (e + 1) % 3, e2 = (e + 2) % 3;
  return g.ax[e1].width[ijk[e1]] * g.ax[e2].width[ijk[e2]];
}

}  // namespace

void assemble_pressure(const PressureInputs& in, Stencil& a) {
  const Box cb = in.g.cells;
  double* diag = a.diag();
  double* rhs = a.rhs();
  double* off[6] = {nullptr, a.off(1), nullptr, a.off(3), nullptr, a.off(5)};
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t c) {
    int ijk[3];
    unpack(cb, c, ijk);
    double ap = 0.0;
    double b = in.volume[c] * eps_change(in.eps, in.eps_old, in.eps_old2, in.a0, in.a1, in.a2, c) / in.dt;
    for (int e = 0; e < 3; ++e) {
      const AxisView& ax = in.g.ax[e];
      const double area = face_area(in.g, ijk, e);
      for (int s = 0; s < 2; ++s) {
        const std::size_t f = cell_face(in.g, ijk, e, s);
        if (s) off[2 * e + 1][c] = 0.0;  // symmetric storage: + couplings only
        const double outward = s ? 1.0 : -1.0;
        b += outward * in.eps_f[e][f] * in.u[e][f] * area;
        const int fe = s ? ijk[e] + 1 : ijk[e];
        if (fixed_face_boundary(in.g, in.bc, e, fe) >= 0) continue;  // prescribed flux
        const int across = s ? ijk[e] + 1 : ijk[e] - 1;
        const bool periodic_self = ax.periodic && ax.n == 1;
        if (periodic_self) continue;  // a one-cell periodic axis couples a cell to itself
        const double coef = in.eps_f[e][f] * in.corr[e][f] * area / gap(ax, fe);
        ap += coef;
        // The + coupling, when there is a cell across (else a pressure
        // outlet, p' = 0 there: only the diagonal).
        if (s && ((across >= 0 && across < ax.n) || ax.periodic)) off[2 * e + 1][c] = coef;
      }
    }
    diag[c] = ap;
    rhs[c] = -b;
  });
}

void correct_velocity(const PressureInputs& in, int d, const double* dp, double* u, double* flux) {
  const Box fb = in.g.faces[d];
  const GridView g = in.g;
  const BoundaryView bc = in.bc;
  const double* eps_f = in.eps_f[d];
  const double* corr = in.corr[d];
  parallel_for_light(fb.size(), [=] WINNOW_HD(std::size_t q) {
    int ijk[3];
    unpack(fb, q, ijk);
    const AxisView& a = g.ax[d];
    const int f = ijk[d];
    if (fixed_face_boundary(g, bc, d, f) < 0) {
      const int lo = lower_cell(a, f), hi = upper_cell(a, f);
      int c[3] = {ijk[0], ijk[1], ijk[2]};
      c[d] = lo;
      const double p_lo = lo >= 0 ? dp[pack(g.cells, c)] : 0.0;
      c[d] = hi;
      const double p_hi = hi >= 0 ? dp[pack(g.cells, c)] : 0.0;
      u[q] -= corr[q] * (p_hi - p_lo) / gap(a, f);
    }
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    flux[q] = eps_f[q] * u[q] * g.ax[e1].width[ijk[e1]] * g.ax[e2].width[ijk[e2]];
  });
}

void add_correction(std::size_t n, const double* dp, double* p) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { p[i] += dp[i]; });
}

}  // namespace winnow::cfd
