// Face values of the coupling fields. The momentum control volume of a
// d-face spans the half cells either side (a half cell at a pressure outlet).
// Averages over it are weighted by those half widths, and the drag and source
// are averaged as the superficial-velocity resistance they make:
// in steady 1-D flow eps dp/dz = -beta u + s with u = U / eps gives
// dp/dz = -(beta / eps^2) U + s / eps, so
//   beta_f = eps_f^2 <beta / eps^2>,  src_f = eps_f <s / eps>
// make the face equation eps_f dp/dz = -beta_f u_f + src_f, u_f = U / eps_f,
// integrate <beta/eps^2> and <s/eps> over the control volume exactly. A bed
// edge on a face then costs no accuracy in the pressure drop (docs/cfd.md).
#include "cfd/face_fields.hpp"

#include "core/parallel_for.hpp"

namespace winnow::cfd {

void compute_face_fields(const FaceFieldInputs& in, int d, const FaceFieldOutputs& out) {
  const Box fb = in.g.faces[d];
  parallel_for_light(fb.size(), [=] WINNOW_HD(std::size_t q) {
    int ijk[3];
    unpack(fb, q, ijk);
    const AxisView& a = in.g.ax[d];
    const int f = ijk[d];
    const int lo = lower_cell(a, f), hi = upper_cell(a, f);
    double wl = 0.0, wh = 0.0;
    std::size_t cl = 0, ch = 0;
    if (lo >= 0) {
      int c[3] = {ijk[0], ijk[1], ijk[2]};
      c[d] = lo;
      cl = pack(in.g.cells, c);
      wl = a.width[lo];
    }
    if (hi >= 0) {
      int c[3] = {ijk[0], ijk[1], ijk[2]};
      c[d] = hi;
      ch = pack(in.g.cells, c);
      wh = a.width[hi];
    }
    const double sl = wl / (wl + wh), sh = wh / (wl + wh);
    double eps = 0.0, rb = 0.0, rs = 0.0;
    if (lo >= 0) {
      const double e = in.eps[cl];
      eps += sl * e;
      rb += sl * in.beta[cl] / (e * e);
      rs += sl * (comp(in.source[cl], d) + in.beta[cl] * comp(in.u_star[cl], d)) / e;
    }
    if (hi >= 0) {
      const double e = in.eps[ch];
      eps += sh * e;
      rb += sh * in.beta[ch] / (e * e);
      rs += sh * (comp(in.source[ch], d) + in.beta[ch] * comp(in.u_star[ch], d)) / e;
    }
    const double beta = eps * eps * rb;
    out.eps[q] = eps;
    out.beta[q] = beta;
    out.src[q] = eps * rs;
    out.corr[q] = in.dt * eps / (in.density * eps + beta * in.dt);
    const int b = fixed_face_boundary(in.g, in.bc, d, f);
    if (b >= 0) out.u[q] = in.bc.kind[b] == kInlet ? inlet_velocity(in.g, in.bc, b, ijk, d) / eps : 0.0;
  });
}

}  // namespace winnow::cfd
