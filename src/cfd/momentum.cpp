// Momentum predictor rows on the MAC grid. For velocity component d at a
// d-face, the control volume (CV) runs from the cell centre below to the cell
// centre above (to the boundary, half a cell, at a pressure outlet). Its
// faces normal to d lie at cell centres, those normal to e != d on the cell
// edges. The equation is He et al. (2020) Eq. 2 in non-conservative form,
// rho eps Du/Dt = ... (Eq. 2 minus u times Eq. 1), its convective term written
// sum F (u_face - u_P) over the CV faces, so a changing eps adds no spurious
// source (docs/cfd.md "Momentum").
//
// Two passes: one over the CV faces of each axis works out what the face
// adds to the rows either side (it is computed once, not once per row), one
// over the rows adds up its six faces and the cell terms.
#include "cfd/momentum.hpp"

#include <cmath>

#include "core/parallel_for.hpp"

namespace winnow::cfd {

namespace {

enum : int { kUnknown = 0, kFixed = 1, kNone = 2, kMissing = 3 };
enum : int { kLoDiag = 0, kLoOff = 1, kLoRhs = 2, kHiDiag = 3, kHiOff = 4, kHiRhs = 5 };

// A value of u_d on the line through a CV face: an unknown (idx into u), a
// prescribed value (wall, inlet), the zero-gradient image of the last node
// (free slip, outlet), or nothing (beyond a boundary). pos: its coordinate
// along the line relative to the CV face.
struct Node {
  int kind = kMissing;
  std::size_t idx = 0;
  double value = 0.0;
  double pos = 0.0;
};

struct Kernel {
  MomentumInputs in;
  double* out[6];
};

// Node r of the d-faces along d (d-face r), relative to coordinate x0.
WINNOW_HD_INLINE Node face_node(const MomentumInputs& in, int ijk[3], int r, double x0) {
  const int d = in.d;
  const AxisView& a = in.g.ax[d];
  Node nd;
  double shift = 0.0;
  if (a.periodic) {
    const double length = a.face[a.n] - a.face[0];
    while (r < 0) { r += a.n; shift -= length; }
    while (r >= a.n) { r -= a.n; shift += length; }
  } else if (r < 0 || r > a.n) {
    return nd;
  }
  const int keep = ijk[d];
  ijk[d] = r;
  nd.idx = pack(in.g.faces[d], ijk);
  ijk[d] = keep;
  nd.value = in.u_ex[d][nd.idx];
  nd.pos = a.face[r] + shift - x0;
  nd.kind = fixed_face_boundary(in.g, in.bc, d, r) >= 0 ? kFixed : kUnknown;
  return nd;
}

// Node r of the rows along e != d (cell centres along e; r = -1 and n are the
// boundaries), relative to coordinate x0.
WINNOW_HD_INLINE Node centre_node(const MomentumInputs& in, int ijk[3], int e, int r, double x0) {
  const AxisView& a = in.g.ax[e];
  Node nd;
  double shift = 0.0, at;
  if (a.periodic) {
    const double length = a.face[a.n] - a.face[0];
    while (r < 0) { r += a.n; shift -= length; }
    while (r >= a.n) { r -= a.n; shift += length; }
  } else if (r < -1 || r > a.n) {
    return nd;
  }
  const int keep = ijk[e];
  if (r == -1 || r == a.n) {  // a boundary node, on the boundary
    const int b = boundary_of(e, r < 0 ? 0 : 1);
    ijk[e] = r < 0 ? 0 : a.n - 1;
    const std::size_t inside = pack(in.g.faces[in.d], ijk);
    ijk[e] = keep;
    nd.pos = a.face[r < 0 ? 0 : a.n] - x0;
    if (in.bc.kind[b] == kNoSlip) {
      nd.kind = kFixed;
      nd.value = in.bc.velocity[b][in.d];
    } else if (in.bc.kind[b] == kInlet) {
      nd.kind = kFixed;  // the inlet's superficial tangential velocity, made interstitial
      nd.value = inlet_edge_velocity(in.g, in.bc, b, ijk, in.d) / in.eps_f[inside];
    } else {
      nd.kind = kNone;
      nd.value = in.u_ex[in.d][inside];
    }
    return nd;
  }
  at = a.centre[r] + shift;
  ijk[e] = r;
  nd.idx = pack(in.g.faces[in.d], ijk);
  ijk[e] = keep;
  nd.value = in.u_ex[in.d][nd.idx];
  nd.pos = at - x0;
  nd.kind = kUnknown;
  return nd;
}

// van Leer (1974): psi(r) = (r + |r|) / (1 + |r|), TVD, second order where smooth.
WINNOW_HD_INLINE double van_leer(double r) {
  const double a = fabs(r);
  return (r + a) / (1.0 + a);
}

// Limited value at the face (position 0) between upwind node u and downwind
// dn, with uu upwind of u. Without uu (u on or next to a boundary) the
// linear interpolant.
WINNOW_HD_INLINE double limited_face_value(const Node& uu, const Node& u, const Node& dn) {
  const double dd = dn.value - u.value;
  if (dd == 0.0) return u.value;
  const double w = -u.pos / (dn.pos - u.pos);
  double psi = 1.0;
  if (uu.kind != kMissing) {
    const double gd = dd / (dn.pos - u.pos);
    const double gu = (u.value - uu.value) / (u.pos - uu.pos);
    psi = van_leer(gu / gd);
  }
  return u.value + psi * w * dd;
}

// The transpose and bulk parts of the viscous stress (docs/cfd.md "Viscous
// term"), explicit from u_ex: through each CV face the flux
// [eps mu (grad u)^T - 2/3 eps mu (div u) I] . n A of component d, added
// to the right-hand sides of the rows either side (+ below, - above). With
// uniform eps a row's faces sum to mu A_d (div_hi - div_lo) exactly, zero
// where continuity holds. The rows of an outlet's own normal velocity take
// none (zero normal gradient of the stress there).

// Face of axis e on side s (0 lower, 1 upper) of the cell c, in the e-face box.
WINNOW_HD_INLINE std::size_t face_of_cell(const GridView& g, const int c[3], int e, int s) {
  int r[3] = {c[0], c[1], c[2]};
  r[e] = s ? c[e] + 1 : c[e];
  if (g.ax[e].periodic && r[e] == g.ax[e].n) r[e] = 0;
  return pack(g.faces[e], r);
}

// Through the CV face normal to d at the centre of cell c (index q):
// eps_c mu (du_d/dx_d - 2/3 div u) A, from the cell's own faces.
WINNOW_HD_INLINE double centre_stress_flux(const MomentumInputs& in, const int c[3], std::size_t q, double area) {
  double div = 0.0, own = 0.0;
  for (int e = 0; e < 3; ++e) {
    const double g = (in.u_ex[e][face_of_cell(in.g, c, e, 1)] - in.u_ex[e][face_of_cell(in.g, c, e, 0)]) /
                     in.g.ax[e].width[c[e]];
    div += g;
    if (e == in.d) own = g;
  }
  return in.eps[q] * in.viscosity * (own - (2.0 / 3.0) * div) * area;
}

// Whether d-face f is a pressure outlet's own face.
WINNOW_HD_INLINE bool outlet_face(const MomentumInputs& in, int f) {
  const AxisView& a = in.g.ax[in.d];
  if (a.periodic || (f > 0 && f < a.n)) return false;
  return in.bc.kind[boundary_of(in.d, f == 0 ? 0 : 1)] == kOutlet;
}

// Through a CV face normal to e != d (an edge, area gap_d w_t):
// eps_edge mu du_e/dx_d gap_d w_t = eps_edge mu (u_e,hi - u_e,lo) w_t, u_e on
// the e-faces of the cells either side of the d-face (boundary e-faces hold
// their own values: 0 at walls, so none at a free-slip wall). None where a
// cell is missing (the d-face is an outlet's own).
WINNOW_HD_INLINE double edge_stress_flux(const MomentumInputs& in, const int cells[2], double eps_edge,
                                         const double u_e[2], double width_t) {
  if (!in.deviatoric || cells[0] < 0 || cells[1] < 0) return 0.0;
  return eps_edge * in.viscosity * (u_e[1] - u_e[0]) * width_t;
}

// What a CV face with flux F (along +axis), diffusion coefficient D and nodes
// ll, lo | hi, hh adds to rows lo and hi; index q into the axis's CV faces.
// stress_lo, stress_hi: the explicit stress flux (along +axis) the rows lo
// and hi see through it (0 where a row takes none).
WINNOW_HD_INLINE void face_contribution(double* const* out, std::size_t q, double rho, double flux, double diff,
                                        const Node& ll, const Node& lo, const Node& hi, const Node& hh,
                                        double stress_lo, double stress_hi) {
  double c[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const bool active = lo.kind != kNone && hi.kind != kNone && !(lo.kind == kUnknown && hi.kind == kUnknown &&
                                                                 lo.idx == hi.idx);  // one-cell periodic axis
  if (active) {
    // Implicit diffusion and upwind convection: a_nb = D + rho max(inflow, 0).
    const double a_lo = diff + (flux < 0.0 ? -rho * flux : 0.0);
    const double a_hi = diff + (flux > 0.0 ? rho * flux : 0.0);
    c[kLoDiag] = a_lo;
    if (hi.kind == kUnknown) c[kLoOff] = a_lo;
    else c[kLoRhs] = a_lo * hi.value;
    c[kHiDiag] = a_hi;
    if (lo.kind == kUnknown) c[kHiOff] = a_hi;
    else c[kHiRhs] = a_hi * lo.value;
    // Deferred correction to the van Leer face value, from the old field:
    // -rho F_out (u_f - u_f,upwind) on each side.
    const bool up_lo = flux >= 0.0;
    const double upwind = up_lo ? lo.value : hi.value;
    const double face = up_lo ? limited_face_value(ll, lo, hi) : limited_face_value(hh, hi, lo);
    const double corr = rho * flux * (face - upwind);
    c[kLoRhs] -= corr;
    c[kHiRhs] += corr;
  } else if (hi.kind == kNone && lo.kind == kUnknown && flux < 0.0) {
    // Backflow in through a pressure outlet (a zero-gradient node beyond it,
    // and a free-slip wall carries no flux): the gas enters with none of this
    // component ("inletOutlet", inflow value 0), upwind and implicit. Zero
    // gradient would let the backflow feed itself and grow without bound.
    c[kLoDiag] = -rho * flux;
  } else if (lo.kind == kNone && hi.kind == kUnknown && flux > 0.0) {
    c[kHiDiag] = rho * flux;
  }
  c[kLoRhs] += stress_lo;
  c[kHiRhs] -= stress_hi;
  for (int k = 0; k < 6; ++k) out[k][q] = c[k];
}

// A CV face normal to e != d (an edge of the d-face grid) at e-index g,
// from the cells below and above the d-face (`cells`, -1 where there is
// none): the volume flux (halves of the two e-faces), the mean void fraction
// of the cells around the edge, and the e-velocities of those e-faces.
struct EdgeFace {
  double flux = 0.0, eps = 0.0, u_e[2] = {0.0, 0.0};
};

WINNOW_HD_INLINE EdgeFace edge_face(const MomentumInputs& in, const int ijk[3], int e, int g, const int cells[2]) {
  const int d = in.d;
  const AxisView& ae = in.g.ax[e];
  EdgeFace f;
  double eps = 0.0;
  int count = 0;
  int r[3] = {ijk[0], ijk[1], ijk[2]};
  for (int s = 0; s < 2; ++s) {
    if (cells[s] < 0) continue;
    r[d] = cells[s];
    r[e] = g;
    const std::size_t fe = pack(in.g.faces[e], r);
    f.flux += 0.5 * in.flux[e][fe];
    f.u_e[s] = in.u_ex[e][fe];
    for (int side = -1; side <= 0; ++side) {  // the cells either side of the edge along e
      int ce = g + side;
      if (ce < 0 || ce >= ae.n) {
        if (!ae.periodic) continue;
        ce = (ce + ae.n) % ae.n;
      }
      r[e] = ce;
      eps += in.eps[pack(in.g.cells, r)];
      ++count;
    }
  }
  f.eps = eps / count;
  return f;
}

WINNOW_HD_INLINE Node shifted(Node n, double x0) {
  n.pos -= x0;
  return n;
}

// CV faces normal to d: at the centres of the cells along d (the cell box),
// between d-faces c and c + 1. One index per line along d, nodes sliding.
void same_axis_faces_sliding(const Kernel& k) {
  Box lines = k.in.g.cells;
  lines.m[k.in.d] = 1;
  parallel_for_items(lines.size(), std::size_t(k.in.g.cells.m[k.in.d]), [=] WINNOW_HD(std::size_t line) {
    const MomentumInputs& in = k.in;
    const int d = in.d;
    int ijk[3];
    unpack(lines, line, ijk);
    const AxisView& a = in.g.ax[d];
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    const double area = in.g.ax[e1].width[ijk[e1]] * in.g.ax[e2].width[ijk[e2]];
    Node ll = face_node(in, ijk, -1, 0.0), lo = face_node(in, ijk, 0, 0.0), hi = face_node(in, ijk, 1, 0.0);
    for (int c = 0; c < a.n; ++c) {
      const Node hh = face_node(in, ijk, c + 2, 0.0);
      ijk[d] = c;
      const std::size_t q = pack(in.g.cells, ijk);
      const double stress = in.deviatoric ? centre_stress_flux(in, ijk, q, area) : 0.0;
      ijk[d] = 0;
      const double x0 = a.centre[c];
      const double flux = 0.5 * (in.flux[d][lo.idx] + in.flux[d][hi.idx]);
      const double diff = in.viscosity * in.eps[q] * area / a.width[c];
      face_contribution(k.out, q, in.density, flux, diff, shifted(ll, x0), shifted(lo, x0), shifted(hi, x0),
                        shifted(hh, x0), outlet_face(in, c) ? 0.0 : stress, outlet_face(in, c + 1) ? 0.0 : stress);
      ll = lo;
      lo = hi;
      hi = hh;
    }
  });
}

// CV faces normal to e != d: on the edges, e-face g between rows g-1 and g.
// One index per line along e; the four nodes around each face slide along.
void cross_axis_faces_sliding(const Kernel& k, int e, const Box& vb) {
  Box lines = vb;  // the line starts: vb with one entry along e
  lines.m[e] = 1;
  parallel_for_items(lines.size(), std::size_t(vb.m[e]), [=] WINNOW_HD(std::size_t line) {
    const MomentumInputs& in = k.in;
    const int d = in.d, t = 3 - d - e;
    int ijk[3];
    unpack(lines, line, ijk);
    const AxisView& ae = in.g.ax[e];
    const AxisView& ad = in.g.ax[d];
    const int cells[2] = {lower_cell(ad, ijk[d]), upper_cell(ad, ijk[d])};
    const double area = gap(ad, ijk[d]) * in.g.ax[t].width[ijk[t]];
    Node ll = centre_node(in, ijk, e, -2, 0.0), lo = centre_node(in, ijk, e, -1, 0.0);
    Node hi = centre_node(in, ijk, e, 0, 0.0);
    for (int g = 0; g < vb.m[e]; ++g) {
      const Node hh = centre_node(in, ijk, e, g + 1, 0.0);
      const double x0 = ae.face[g];
      const EdgeFace f = edge_face(in, ijk, e, g, cells);
      const double diff = in.viscosity * f.eps * area / (hi.pos - lo.pos);
      const double stress = edge_stress_flux(in, cells, f.eps, f.u_e, in.g.ax[t].width[ijk[t]]);
      int r[3] = {ijk[0], ijk[1], ijk[2]};
      r[e] = g;
      face_contribution(k.out, pack(vb, r), in.density, f.flux, diff, shifted(ll, x0), shifted(lo, x0), shifted(hi, x0),
                        shifted(hh, x0), stress, stress);
      ll = lo;
      lo = hi;
      hi = hh;
    }
  });
}

// The same per face: one index per CV face, consecutive along x. Along y
// and z this beats sliding along the line, whose every step is a cache miss.
void same_axis_faces_each(const Kernel& k) {
  const Box cb = k.in.g.cells;
  parallel_for_light(cb.size(), [=] WINNOW_HD(std::size_t q) {
    const MomentumInputs& in = k.in;
    const int d = in.d;
    int ijk[3];
    unpack(cb, q, ijk);
    const int c = ijk[d];
    const AxisView& a = in.g.ax[d];
    const double x0 = a.centre[c];
    const Node ll = face_node(in, ijk, c - 1, x0), lo = face_node(in, ijk, c, x0);
    const Node hi = face_node(in, ijk, c + 1, x0), hh = face_node(in, ijk, c + 2, x0);
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    const double area = in.g.ax[e1].width[ijk[e1]] * in.g.ax[e2].width[ijk[e2]];
    const double flux = 0.5 * (in.flux[d][lo.idx] + in.flux[d][hi.idx]);
    const double diff = in.viscosity * in.eps[q] * area / a.width[c];
    const double stress = in.deviatoric ? centre_stress_flux(in, ijk, q, area) : 0.0;
    face_contribution(k.out, q, in.density, flux, diff, ll, lo, hi, hh, outlet_face(in, c) ? 0.0 : stress,
                      outlet_face(in, c + 1) ? 0.0 : stress);
  });
}

void cross_axis_faces_each(const Kernel& k, int e, const Box& vb) {
  parallel_for_light(vb.size(), [=] WINNOW_HD(std::size_t q) {
    const MomentumInputs& in = k.in;
    const int d = in.d, t = 3 - d - e;
    int ijk[3];
    unpack(vb, q, ijk);
    const int g = ijk[e];
    const AxisView& ae = in.g.ax[e];
    const AxisView& ad = in.g.ax[d];
    const double x0 = ae.face[g];
    const Node ll = centre_node(in, ijk, e, g - 2, x0), lo = centre_node(in, ijk, e, g - 1, x0);
    const Node hi = centre_node(in, ijk, e, g, x0), hh = centre_node(in, ijk, e, g + 1, x0);
    const int cells[2] = {lower_cell(ad, ijk[d]), upper_cell(ad, ijk[d])};
    const EdgeFace f = edge_face(in, ijk, e, g, cells);
    const double area = gap(ad, ijk[d]) * in.g.ax[t].width[ijk[t]];
    const double diff = in.viscosity * f.eps * area / (hi.pos - lo.pos);
    const double stress = edge_stress_flux(in, cells, f.eps, f.u_e, in.g.ax[t].width[ijk[t]]);
    face_contribution(k.out, q, in.density, f.flux, diff, ll, lo, hi, hh, stress, stress);
  });
}

// The CV-face contributions of the three axes, for the row pass.
struct CvView {
  const double* c[3][6];
  Box box[3];  // axis d: the cell box; e != d: the d-face box with face count along e
};

// The rows: cell terms plus the six CV faces.
void rows(const MomentumInputs& in, const CvView cv, double* diag, double* rhs, double* const* offp) {
  const Box fb = in.g.faces[in.d];
  double* o0 = offp[0];
  double* o1 = offp[1];
  double* o2 = offp[2];
  double* o3 = offp[3];
  double* o4 = offp[4];
  double* o5 = offp[5];
  parallel_for_light(fb.size(), [=] WINNOW_HD(std::size_t q) {
    const int d = in.d;
    int ijk[3];
    unpack(fb, q, ijk);
    double* off[6] = {o0, o1, o2, o3, o4, o5};
    const AxisView& ad = in.g.ax[d];
    const int f = ijk[d];
    if (fixed_face_boundary(in.g, in.bc, d, f) >= 0) {  // prescribed: identity row
      for (int n = 0; n < 6; ++n) off[n][q] = 0.0;
      diag[q] = 1.0;
      rhs[q] = in.u[q];
      return;
    }
    const int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
    const double h = gap(ad, f);
    const double area = in.g.ax[e1].width[ijk[e1]] * in.g.ax[e2].width[ijk[e2]];
    const double volume = h * area, rho = in.density, eps_f = in.eps_f[q];
    const double history = in.u_old2 ? -in.a1 * in.u[q] - in.a2 * in.u_old2[q] : -in.a1 * in.u[q];
    double ap = volume * (rho * eps_f * in.a0 / in.dt + in.beta_f[q]);
    double b = volume * (rho * eps_f * history / in.dt + eps_f * rho * in.gravity + in.src_f[q]);
    // -eps grad p over the CV: eps_f A (p_lo - p_hi); an outlet holds p at the boundary.
    const int lo = lower_cell(ad, f), hi = upper_cell(ad, f);
    int c[3] = {ijk[0], ijk[1], ijk[2]};
    c[d] = lo;
    const double p_lo = lo >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(d, 0), ijk);
    c[d] = hi;
    const double p_hi = hi >= 0 ? in.p[pack(in.g.cells, c)] : outlet_pressure(in.g, in.bc, boundary_of(d, 1), ijk);
    b += eps_f * area * (p_lo - p_hi);
    // The outlet's own face: backflow through it brings no momentum in
    // (as for the tangential components in face_contribution), which damps
    // it: -rho F_out (0 - u) with F_out < 0 the outward flux.
    if (hi < 0 && in.flux[d][q] < 0.0) ap -= rho * in.flux[d][q];
    if (lo < 0 && in.flux[d][q] > 0.0) ap += rho * in.flux[d][q];
    for (int e = 0; e < 3; ++e) {
      // This row is "hi" of the CV face below it and "lo" of the one above;
      // along d there is none beyond a pressure outlet (zero gradient).
      int r[3] = {ijk[0], ijk[1], ijk[2]};
      double off_below = 0.0, off_above = 0.0;
      const bool has_below = e != d || lo >= 0, has_above = e != d || hi >= 0;
      if (e == d) r[d] = lo;
      if (has_below) {
        const std::size_t below = pack(cv.box[e], r);
        ap += cv.c[e][kHiDiag][below];
        off_below = cv.c[e][kHiOff][below];
        b += cv.c[e][kHiRhs][below];
      }
      if (e == d) {
        r[d] = hi;
      } else {
        r[e] = ijk[e] + 1;
        if (in.g.ax[e].periodic && r[e] == in.g.ax[e].n) r[e] = 0;
      }
      if (has_above) {
        const std::size_t above = pack(cv.box[e], r);
        ap += cv.c[e][kLoDiag][above];
        off_above = cv.c[e][kLoOff][above];
        b += cv.c[e][kLoRhs][above];
      }
      off[2 * e][q] = off_below;
      off[2 * e + 1][q] = off_above;
    }
    diag[q] = ap;
    rhs[q] = b;
  });
}

}  // namespace

void assemble_momentum(const MomentumInputs& in, MomentumScratch& scratch, Stencil& a) {
  const int d = in.d;
  CvView cv;
  for (int e = 0; e < 3; ++e) {
    Box vb = in.g.faces[d];
    if (e == d) vb = in.g.cells;
    else vb.m[e] = face_count(in.g.ax[e]);
    cv.box[e] = vb;
    Kernel k{in, {}};
    for (int n = 0; n < 6; ++n) {
      scratch.c[e][n].resize(vb.size());
      k.out[n] = scratch.c[e][n].data();
      cv.c[e][n] = k.out[n];
    }
    // Along x the line-sliding kernels (memory contiguous), else per face.
    if (e == d) {
      if (e == 0) same_axis_faces_sliding(k);
      else same_axis_faces_each(k);
    } else {
      if (e == 0) cross_axis_faces_sliding(k, e, vb);
      else cross_axis_faces_each(k, e, vb);
    }
  }
  double* off[6];
  for (int n = 0; n < 6; ++n) off[n] = a.off(n);
  rows(in, cv, a.diag(), a.rhs(), off);
}

void explicit_velocity(const GridView& g, const BoundaryView& bc, int d, double w, const double* u,
                       const double* u_old2, double* out) {
  const Box fb = g.faces[d];
  parallel_for_light(fb.size(), [=] WINNOW_HD(std::size_t q) {
    int ijk[3];
    unpack(fb, q, ijk);
    const bool fixed = fixed_face_boundary(g, bc, d, ijk[d]) >= 0;
    out[q] = fixed || !u_old2 ? u[q] : u[q] + w * (u[q] - u_old2[q]);
  });
}

void extrapolate(std::size_t n, double w, const double* a, const double* a_old, double* out) {
  parallel_for_light(n, [=] WINNOW_HD(std::size_t i) { out[i] = a[i] + w * (a[i] - a_old[i]); });
}

}  // namespace winnow::cfd
