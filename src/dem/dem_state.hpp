#pragma once
// Everything that evolves in a DEM run, copied to the host: what a
// checkpoint holds. Restoring it continues a run bit for bit, so it keeps
// the particles in their current (sorted) order and the neighbour list as
// built, not just the physical state.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/mesh_contact_slot.hpp"
#include "dem/particles.hpp"

namespace winnow {

struct NeighborListState {
  long rebuilds = 0;
  std::vector<Vec3> pos_at_build;
  std::vector<int> row_start, partner, reverse_start, reverse_pair;
  std::vector<Vec3> shear, rolling_spring;
  std::vector<std::uint8_t> touching;
};

struct WallContactsState {
  int n_walls = 0;
  // Per particle: its slot, or -1 (dem/wall_contacts.hpp). Empty in a
  // checkpoint of before slots, which held a slot per particle.
  std::vector<int> slot;
  std::vector<Vec3> shear;    // tangential springs, n_walls per slot
  std::vector<Vec3> rolling;  // rolling springs, n_walls per slot, or empty (none kept: zero)
  std::vector<std::uint64_t> active;    // per slot
  std::vector<MeshContactSlot> mesh_slots;  // kMeshContactSlots per particle, or none without meshes
};

// The coupled DEM server's per-particle fluid forces of its last
// evaluation (current order, ParticleFluidForces in coupling/fluid_force.hpp),
// so that a restarted coupled run resumes where it stopped: the first
// results it returns carry the sources, and the first sub-step kicks with
// the forces the run had. Absent (present = false) in a DEM-only run's
// checkpoint.
struct FluidForceState {
  bool present = false;
  std::vector<int> host_cell;
  std::vector<Vec3> drag_force, fluid_velocity;
  std::vector<double> drag_coefficient, void_fraction;
};

struct DemState {
  double time = 0.0;
  long steps = 0;
  double time_step = 0.0;
  HostParticles particles;  // current order
  NeighborListState list;
  WallContactsState walls;
  std::vector<long> outlet_count;
  std::vector<double> outlet_mass;
  std::int64_t next_id = 0;
  std::vector<Vec3> wall_positions;  // point, lo, hi of each wall (they may move)
  std::vector<std::string> insertion_states;  // Inserter::state() of each
  FluidForceState fluid;
};

}  // namespace winnow
