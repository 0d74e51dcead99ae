#pragma once
// The fluid force on every particle (He et al. 2020, Eqs. 5, 6 and 9):
// F = -V_p grad P + K (u_p - v_p), with u_p the fluid velocity of the host
// cell (nearest centre) carried to the particle by the cell's gradient,
// u_p = u_c + (grad u)_c (x_p - x_c), and K the drag law's coefficient at
// the particle's void fraction: its own (Eq. 10) or its host cell's
// (docs/coupling.md, "Which void fraction the drag law sees").
#include "core/device_array.hpp"
#include "coupling/cell_locator.hpp"
#include "coupling/drag_law.hpp"
#include "coupling/fluid_field.hpp"
#include "dem/particles.hpp"

namespace winnow {

struct FluidForceInputs {
  CellLocatorView cells;
  FluidFieldView fluid;
  DragLaw drag;
  // Exactly one of the two: per particle (Eq. 10), or per cell (each
  // particle then sees its host cell's).
  const double* void_fraction = nullptr;
  const double* cell_void_fraction = nullptr;
  // Optional per particle: a cell index to start the host search from (the
  // previous host), each in [0, cells), or -1 (none: a new particle).
  const int* previous_host = nullptr;
  // Optional, with previous_host: where each particle's host was last
  // searched for and the squared radius of the ball about it in which that
  // host stays the nearest centre (nearest_cell_margin2). A particle still
  // inside its ball keeps its host without a search: the same host the
  // search would find (it is the strictly nearest), so the results do not
  // change. Both or neither.
  const Vec3* host_anchor = nullptr;
  const double* host_margin2 = nullptr;
  // false: only the external force and the hosts (with their margins) are
  // written; the record of ParticleFluidForces below (drag, K, u_p, ε) keeps
  // the last recorded evaluation's, size included. For the DEM sub-steps
  // after which nothing reads the record (the cell pass reads the last
  // one's): 64 bytes a particle not written.
  bool record = true;
};

// Per-particle results of one evaluation, in the particles' current order
// (the record: of the last evaluation with `record` set).
struct ParticleFluidForces {
  DeviceArray<int> host_cell;
  DeviceArray<Vec3> host_anchor;        // where host_cell was last searched for
  DeviceArray<double> host_margin2;     // the ball about host_anchor where it stays the host
  DeviceArray<Vec3> drag_force;         // K (u_p - v_p)
  DeviceArray<double> drag_coefficient; // K, kg/s
  DeviceArray<Vec3> fluid_velocity;     // u_p
  DeviceArray<double> void_fraction;    // the ε the drag law was given (before its clipping)
};

// Writes F into the particles' external force (the coupling owns that hook
// while coupled) and fills `out`.
void compute_fluid_forces(Particles& p, const FluidForceInputs& in, ParticleFluidForces& out);

}  // namespace winnow
