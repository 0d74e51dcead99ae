#pragma once
// The evolving DEM state where it lives — the device arrays of a running
// system, or the host vectors of a DemState — without copying it: what a
// checkpoint writer reads from, one array at a time through a bounded host
// buffer, so that writing the checkpoint of a bed of millions of spheres
// does not hold a second, host copy of the whole state (DemSystem::save
// would; issue 15 measured it doubling the server's peak memory).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/device_array.hpp"
#include "dem/dem_state.hpp"

namespace winnow {

// One array: `count` values of `element_size` bytes at `data`, in device
// memory (read only through copy_device_to_host) or in host memory.
struct StateArray {
  const void* data = nullptr;
  std::size_t element_size = 0, count = 0;
  bool on_device = false;

  template <class T>
  static StateArray of(const DeviceArray<T>& a) {
    return {a.data(), sizeof(T), a.size(), true};
  }
  template <class T>
  static StateArray of(const std::vector<T>& v) {
    return {v.data(), sizeof(T), v.size(), false};
  }
};

// DemState's fields, as views of arrays; the few small ones (outlet totals,
// wall positions, insertion states) are held here by value.
struct DemStateView {
  double time = 0.0, time_step = 0.0;
  long steps = 0, rebuilds = 0;
  int n_walls = 0;
  std::int64_t next_id = 0;
  StateArray pos, vel, omega, force, torque, ext_force, ext_torque, radius, mass, material, id;
  // The neighbour list's fields with their checkpoint sections, in the order
  // of dem/neighbor_list_fields.hpp's table.
  struct ListSection {
    const char* section;
    StateArray array;
  };
  std::vector<ListSection> list;
  StateArray wall_slot, wall_shear, wall_rolling, wall_active, mesh_slots;
  std::vector<std::int64_t> outlet_count;
  std::vector<double> outlet_mass;
  std::vector<Vec3> wall_positions;
  std::vector<std::string> insertion_states;
  bool fluid_present = false;
  StateArray host_cell, drag_force, fluid_velocity, drag_coefficient, void_fraction;
};

// The particle arrays of `p`, a host (HostParticles) or device (Particles)
// set: both name their arrays alike, so one list serves both.
template <class ParticleArrays>
void view_particles(DemStateView& v, const ParticleArrays& p) {
  v.pos = StateArray::of(p.pos);
  v.vel = StateArray::of(p.vel);
  v.omega = StateArray::of(p.omega);
  v.force = StateArray::of(p.force);
  v.torque = StateArray::of(p.torque);
  v.ext_force = StateArray::of(p.ext_force);
  v.ext_torque = StateArray::of(p.ext_torque);
  v.radius = StateArray::of(p.radius);
  v.mass = StateArray::of(p.mass);
  v.material = StateArray::of(p.material);
  v.id = StateArray::of(p.id);
}

// A view of a host state (it must outlive the view).
DemStateView view_of(const DemState& s);

}  // namespace winnow
