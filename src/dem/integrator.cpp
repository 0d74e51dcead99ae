#include "dem/integrator.hpp"

#include "core/parallel_for.hpp"

namespace winnow {

void kick_and_drift(Particles& p, double dt) {
  const ParticleView v = p.view();
  const double h = 0.5 * dt;
  parallel_for(v.n, [=] WINNOW_HD(std::size_t i) {
    const double m = v.mass[i], r = v.radius[i];
    v.vel[i] += (h / m) * v.force[i];
    v.omega[i] += (h / (0.4 * m * r * r)) * v.torque[i];
    v.pos[i] += dt * v.vel[i];
  });
}

void kick(Particles& p, double dt) {
  const ParticleView v = p.view();
  const double h = 0.5 * dt;
  parallel_for(v.n, [=] WINNOW_HD(std::size_t i) {
    const double m = v.mass[i], r = v.radius[i];
    v.vel[i] += (h / m) * v.force[i];
    v.omega[i] += (h / (0.4 * m * r * r)) * v.torque[i];
  });
}

}  // namespace winnow
