#include "dem/integrator.hpp"

#include "core/parallel_for.hpp"

namespace winnow {

void kick_and_drift(Particles& p, double dt, const PeriodicBox& box) {
  const ParticleView v = p.view();
  const double h = 0.5 * dt;
  const bool wrap = box.any();
  parallel_for(v.n, [=] WINNOW_HD(std::size_t i) {
    half_kick(v.vel[i], v.omega[i], v.force[i], v.torque[i], v.mass[i], v.radius[i], h);
    v.pos[i] += dt * v.vel[i];
    if (wrap) v.pos[i] = box.wrap(v.pos[i]);
  });
}

}  // namespace winnow
