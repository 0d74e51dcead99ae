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
  if (fixed_face_boundary(in.g, in.bc, e, fe) >= 0) return false;
  const AxisView& a = in.g.ax[e];
  const int lo = lower_cell(a, fe), hi = upper_cell(a, fe);
  int c[3] = {ijk[0], ijk[1], ijk[2]};
  c[e] = lo;
  const double p_lo = lo >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(e, 0), ijk);
  c[e] = hi;
  const double p_hi = hi >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(e, 1), ijk);
  grad = (p_hi - p_lo) / gap(a, fe);
  return true;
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
