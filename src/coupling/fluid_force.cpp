#include "coupling/fluid_force.hpp"

#include "core/parallel_for.hpp"

#include <stdexcept>

namespace winnow {

void compute_fluid_forces(Particles& p, const FluidForceInputs& in, ParticleFluidForces& out) {
  const std::size_t n = p.size();
  out.host_cell.resize(n);
  out.host_anchor.resize(n);
  out.host_margin2.resize(n);
  // The memo is read and rewritten in place: a particle that keeps its host
  // keeps its entry.
  if (in.host_margin2 && (!in.previous_host || in.host_margin2 != out.host_margin2.data() ||
                          in.host_anchor != out.host_anchor.data()))
    throw std::logic_error("compute_fluid_forces: the host margins must be the output's own, with the hosts");
  if (in.record) {
    out.drag_force.resize(n);
    out.drag_coefficient.resize(n);
    out.fluid_velocity.resize(n);
    out.void_fraction.resize(n);
  }
  p.hold_external_force();
  const ParticleView v = p.view();
  const FluidForceInputs c = in;
  int* cell_of = out.host_cell.data();
  Vec3* anchor = out.host_anchor.data();
  double* margin2 = out.host_margin2.data();
  Vec3* drag = out.drag_force.data();
  double* coeff = out.drag_coefficient.data();
  Vec3* u_at = out.fluid_velocity.data();
  double* eps_at = out.void_fraction.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const Vec3 x = v.pos[i];
    const int guess = c.previous_host ? c.previous_host[i] : -1;
    int cell = guess;
    // Most particles move a tiny part of a cell per sub-step: inside the
    // ball where their host stays nearest, nothing is searched.
    if (!(guess >= 0 && c.host_margin2 && inside_host_margin(x, c.host_anchor[i], c.host_margin2[i]))) {
      const NearestCell found = nearest_cell(c.cells, x, guess, guess >= 0 ? c.fluid.centre[guess] : Vec3{});
      cell = found.cell;
      anchor[i] = x;
      margin2[i] = nearest_cell_margin2(c.cells, x, cell, found.distance2);
    }
    const Vec3 u = c.fluid.velocity[cell] + c.fluid.velocity_gradient[cell] * (x - c.fluid.centre[cell]);  // Eq. 9
    const Vec3 slip = u - v.vel[i];
    const double d = 2.0 * v.radius[i];
    const double volume = 3.14159265358979323846 / 6.0 * d * d * d;
    const double eps = c.cell_void_fraction ? c.cell_void_fraction[cell] : c.void_fraction[i];
    const double k = drag_coefficient(c.drag, eps, d, c.fluid.density, c.fluid.viscosity, norm(slip));
    const Vec3 f_drag = k * slip;
    cell_of[i] = cell;
    if (c.record) {
      drag[i] = f_drag;
      coeff[i] = k;
      u_at[i] = u;
      eps_at[i] = eps;
    }
    v.ext_force[i] = f_drag - volume * c.fluid.pressure_gradient[cell];  // Eqs. 5-6
  });
}

}  // namespace winnow
