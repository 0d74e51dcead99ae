#pragma once
// Velocity Verlet for translation and rotation of spheres (I = 2/5 m r^2):
//   v(t+dt/2) = v(t) + dt/2 F(t)/m,  x(t+dt) = x(t) + dt v(t+dt/2),
//   forces at t+dt (with the half-step velocities in the damping terms),
//   v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m;  likewise w with T/I.
// The first half kick and the drift are one kernel; the second half kick is
// applied by the force kernel the moment a particle's force is complete
// (sum_particle_forces), which saves a pass over the particle arrays.
#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"

namespace winnow {

// v += h F/m, w += h T/I for a solid sphere.
WINNOW_HD_INLINE void half_kick(Vec3& vel, Vec3& omega, Vec3 force, Vec3 torque, double mass, double radius,
                                double h) {
  vel += (h / mass) * force;
  omega += (h / (0.4 * mass * radius * radius)) * torque;
}

// Also wraps positions into a periodic box's periodic axes.
void kick_and_drift(Particles& p, double dt, const PeriodicBox& box);

}  // namespace winnow
