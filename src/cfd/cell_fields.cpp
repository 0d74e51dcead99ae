#include "cfd/cell_fields.hpp"

#include <cmath>

#include "core/parallel_for.hpp"

namespace winnow::cfd {

namespace {

WINNOW_HD_INLINE std::size_t cell_face(const GridView& g, const int ijk[3], int e, int s) {
  int r[3] = {ijk[0], ijk[1], ijk[2]};
  r[e] = s ? ijk[e] + 1 : ijk[e];
  if (g.ax[e].periodic && r[e] == g.ax[e].n) r[e] = 0;
  return pack(g.faces[e], r);
}

// (p_hi - p_lo) / gap at face fe of axis e of the cells ijk, or false at a
// prescribed-velocity face.
WINNOW_HD_INLINE bool face_gradient(const CellFieldInputs& in, const int ijk[3], int e, int fe, double& grad) {
  const AxisView& a = in.g.ax[e];
  if (a.periodic && fe == a.n) fe = 0;  // the last cell's upper face is the first one (between cells n - 1 and 0)
  if (fixed_face_boundary(in.g, in.bc, e, fe) >= 0) return false;
  const int lo = lower_cell(a, fe), hi = upper_cell(a, fe);
  int c[3] = {ijk[0], ijk[1], ijk[2]};
  c[e] = lo;
  const double p_lo = lo >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(e, 0), ijk);
  c[e] = hi;
  const double p_hi = hi >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(e, 1), ijk);
  grad = (p_hi - p_lo) / gap(a, fe);
  return true;
}

// The particles' force on the gas over eps at a cell, component e, at the
// gas velocity u (its implicit part at u): what that cell adds to a face's
// pressure gradient in face_fields.cpp's weights.
WINNOW_HD_INLINE double particle_force_over_eps(const CellFieldInputs& in, std::size_t k, int e, double u) {
  const double s = e == 0 ? in.source[k].x : (e == 1 ? in.source[k].y : in.source[k].z);
  const double us = e == 0 ? in.u_star[k].x : (e == 1 ? in.u_star[k].y : in.u_star[k].z);
  return (s + in.beta[k] * (us - u)) / in.eps[k];
}

WINNOW_HD_INLINE std::size_t shifted(const CellFieldInputs& in, const int ijk[3], int e, int c_e) {
  int c[3] = {ijk[0], ijk[1], ijk[2]};
  c[e] = c_e;
  return pack(in.g.cells, c);
}

// The same averaged over face fe's momentum CV (half widths), at the face's
// gas velocity: the particles' part of that face's gradient.
WINNOW_HD_INLINE double face_particle_force_over_eps(const CellFieldInputs& in, const int ijk[3], int e, int fe) {
  const AxisView& a = in.g.ax[e];
  if (a.periodic && fe == a.n) fe = 0;
  const int lo = lower_cell(a, fe), hi = upper_cell(a, fe);
  const double wl = lo >= 0 ? a.width[lo] : 0.0, wh = hi >= 0 ? a.width[hi] : 0.0;
  int f[3] = {ijk[0], ijk[1], ijk[2]};
  f[e] = fe;
  const double uf = in.u[e][pack(in.g.faces[e], f)];
  // face_fields.cpp: eps_f dp/dz = -beta_f u_f + src_f, beta_f = eps_f^2 <beta/eps^2>, src_f = eps_f <(s + beta u*)/eps>
  double eps = 0.0, rb = 0.0, rs = 0.0;
  for (int side = 0; side < 2; ++side) {
    const int c = side ? hi : lo;
    if (c < 0) continue;
    const double w = (side ? wh : wl) / (wl + wh);
    const std::size_t k = shifted(in, ijk, e, c);
    const double ek = in.eps[k];
    eps += w * ek;
    rb += w * in.beta[k] / (ek * ek);
    rs += w * particle_force_over_eps(in, k, e, 0.0);
  }
  return rs - eps * rb * uf;
}

// v - v is 0 for a finite v and NaN for an infinite or NaN one (on both back ends).
WINNOW_HD_INLINE bool finite(double v) { return v - v == 0.0; }

WINNOW_HD_INLINE double& at(Vec3& v, int d) { return d == 0 ? v.x : (d == 1 ? v.y : v.z); }

}  // namespace

void cell_velocity(const CellFieldInputs& in, Vec3* out) {
  const Box cb = in.g.cells;
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t c) {
    int ijk[3];
    unpack(cb, c, ijk);
    Vec3 v;
    for (int d = 0; d < 3; ++d)
      at(v, d) = 0.5 * (in.u[d][cell_face(in.g, ijk, d, 0)] + in.u[d][cell_face(in.g, ijk, d, 1)]);
    out[c] = v;
  });
}

void velocity_gradient(const CellFieldInputs& in, const Vec3* cell_u, Mat3* out) {
  const Box cb = in.g.cells;
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t c) {
    int ijk[3];
    unpack(cb, c, ijk);
    Mat3 m;
    for (int j = 0; j < 3; ++j) {
      const AxisView& a = in.g.ax[j];
      const double w = a.width[ijk[j]];
      // The centred velocity on the cell's two j-faces.
      Vec3 side[2];
      for (int s = 0; s < 2; ++s) {
        const int across = ijk[j] + (s ? 1 : -1);
        int r[3] = {ijk[0], ijk[1], ijk[2]};
        if (across >= 0 && across < a.n) {
          r[j] = across;
        } else if (a.periodic) {
          r[j] = (across + a.n) % a.n;
        } else {
          const int b = boundary_of(j, s);
          const int kind = in.bc.kind[b];
          if (kind == kNoSlip) {
            side[s] = Vec3{in.bc.velocity[b][0], in.bc.velocity[b][1], in.bc.velocity[b][2]};
          } else if (kind == kInlet) {
            const double e = in.eps[c];
            side[s] = Vec3{inlet_velocity(in.g, in.bc, b, ijk, 0) / e, inlet_velocity(in.g, in.bc, b, ijk, 1) / e,
                           inlet_velocity(in.g, in.bc, b, ijk, 2) / e};
          } else {
            side[s] = cell_u[c];
          }
          continue;
        }
        const double t = 0.5 * w / gap(a, s ? ijk[j] + 1 : ijk[j]);  // linear, centre to face
        side[s] = cell_u[c] + t * (cell_u[pack(in.g.cells, r)] - cell_u[c]);
      }
      for (int i = 0; i < 3; ++i) {
        double g;
        if (i == j) g = (in.u[i][cell_face(in.g, ijk, i, 1)] - in.u[i][cell_face(in.g, ijk, i, 0)]) / w;
        else g = (comp(side[1], i) - comp(side[0], i)) / w;
        m.m[3 * i + j] = g;
      }
    }
    out[c] = m;
  });
}

void pressure_gradient(const CellFieldInputs& in, Vec3* out) {
  const Box cb = in.g.cells;
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t c) {
    int ijk[3];
    unpack(cb, c, ijk);
    Vec3 gp;
    for (int e = 0; e < 3; ++e) {
      double lo = 0.0, hi = 0.0;
      const bool has_lo = face_gradient(in, ijk, e, ijk[e], lo);
      const bool has_hi = face_gradient(in, ijk, e, ijk[e] + 1, hi);
      double g;
      if (has_lo && has_hi) g = 0.5 * (lo + hi);
      else if (has_lo) g = lo;
      else if (has_hi) g = hi;
      else g = in.density * in.gravity[e];
      // The faces' gradients carry their CVs' mean particle force over eps;
      // the cell's particles feel their own cell's (docs/cfd.md, "Momentum
      // bookkeeping"): the mean is replaced by the cell's value.
      if (in.source && (has_lo || has_hi)) {
        const double mean =
            has_lo && has_hi ? 0.5 * (face_particle_force_over_eps(in, ijk, e, ijk[e]) +
                                      face_particle_force_over_eps(in, ijk, e, ijk[e] + 1))
                             : face_particle_force_over_eps(in, ijk, e, has_lo ? ijk[e] : ijk[e] + 1);
        // The cell's interstitial velocity from the superficial one (the
        // mean of its two faces' fluxes over their area, continuous across
        // a jump of eps), not from the faces' interstitial ones.
        const int a1 = (e + 1) % 3, a2 = (e + 2) % 3;
        const double area = in.g.ax[a1].width[ijk[a1]] * in.g.ax[a2].width[ijk[a2]];
        const double u_cell = 0.5 * (in.flux[e][cell_face(in.g, ijk, e, 0)] + in.flux[e][cell_face(in.g, ijk, e, 1)]) /
                              (area * in.eps[c]);
        g += particle_force_over_eps(in, c, e, u_cell) - mean;
      }
      at(gp, e) = g;
    }
    out[c] = gp;
  });
}

StepDiagnostics diagnose(const CellFieldInputs& in, ChunkSums& sums) {
  const Box cb = in.g.cells;
  const Chunking ch = line_chunks(cb);
  const std::size_t m0 = std::size_t(cb.m[0]);
  sums.prepare(ch.chunks);
  double* slot = sums.slots();
  parallel_for_items(ch.chunks, ch.items_per_chunk * m0, [=] WINNOW_HD(std::size_t k) {
    double worst = 0.0, scale = 0.0, courant = 0.0, bad = 0.0;
    for (std::size_t c = ch.first(k) * m0; c < ch.last(k) * m0; ++c) {
      int ijk[3];
      unpack(cb, c, ijk);
      const double change = in.volume[c] * eps_change(in.eps, in.eps_old, in.eps_old2, in.a0, in.a1, in.a2, c) / in.dt;
      double net = change, through = fabs(change);
      for (int e = 0; e < 3; ++e) {
        const std::size_t lo = cell_face(in.g, ijk, e, 0), hi = cell_face(in.g, ijk, e, 1);
        net += in.flux[e][hi] - in.flux[e][lo];
        through += fabs(in.flux[e][hi]) + fabs(in.flux[e][lo]);
        const double speed = fmax(fabs(in.u[e][lo]), fabs(in.u[e][hi]));
        courant = fmax(courant, speed * in.dt / in.g.ax[e].width[ijk[e]]);
        if (!finite(in.u[e][lo]) || !finite(in.u[e][hi])) bad = 1.0;
      }
      if (!finite(in.p[c]) || !finite(net)) bad = 1.0;
      worst = fmax(worst, fabs(net));
      scale = fmax(scale, through);
    }
    slot[k * ChunkSums::kMaxSums + 0] = worst;
    slot[k * ChunkSums::kMaxSums + 1] = scale;
    slot[k * ChunkSums::kMaxSums + 2] = bad > 0.0 ? -1.0 : courant;  // a negative Courant flags a bad value
  });
  double m[3];
  sums.finish_max(m, 3);
  const double lowest = sums.host_min(2);
  StepDiagnostics d;
  d.finite = lowest >= 0.0 && std::isfinite(m[0]) && std::isfinite(m[1]);
  d.max_courant = m[2];
  d.mass_imbalance = m[1] > 0.0 ? m[0] / m[1] : 0.0;
  return d;
}

}  // namespace winnow::cfd
