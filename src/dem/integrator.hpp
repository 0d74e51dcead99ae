#pragma once
// Velocity Verlet for translation and rotation of spheres (I = 2/5 m r^2):
//   v(t+dt/2) = v(t) + dt/2 F(t)/m,  x(t+dt) = x(t) + dt v(t+dt/2),
//   forces at t+dt (with the half-step velocities in the damping terms),
//   v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m;  likewise w with T/I.
#include "dem/particles.hpp"

namespace winnow {

void kick_and_drift(Particles& p, double dt);
void kick(Particles& p, double dt);

}  // namespace winnow
