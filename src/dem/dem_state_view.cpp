#include "dem/dem_state_view.hpp"

#include "dem/neighbor_list_fields.hpp"

namespace winnow {

DemStateView view_of(const DemState& s) {
  DemStateView v;
  v.time = s.time;
  v.time_step = s.time_step;
  v.steps = s.steps;
  v.rebuilds = s.list.rebuilds;
  v.n_walls = s.walls.n_walls;
  v.next_id = s.next_id;
  view_particles(v, s.particles);
  for_each_list_field(s.list, [&](const char* section, const auto& field, ListFieldLength) {
    v.list.push_back({section, StateArray::of(field)});
  });
  v.wall_slot = StateArray::of(s.walls.slot);
  v.wall_shear = StateArray::of(s.walls.shear);
  v.wall_rolling = StateArray::of(s.walls.rolling);
  v.wall_active = StateArray::of(s.walls.active);
  v.mesh_slots = StateArray::of(s.walls.mesh_slots);
  v.outlet_count.assign(s.outlet_count.begin(), s.outlet_count.end());
  v.outlet_mass = s.outlet_mass;
  v.wall_positions = s.wall_positions;
  v.insertion_states = s.insertion_states;
  v.fluid_present = s.fluid.present;
  v.host_cell = StateArray::of(s.fluid.host_cell);
  v.drag_force = StateArray::of(s.fluid.drag_force);
  v.fluid_velocity = StateArray::of(s.fluid.fluid_velocity);
  v.drag_coefficient = StateArray::of(s.fluid.drag_coefficient);
  v.void_fraction = StateArray::of(s.fluid.void_fraction);
  return v;
}

}  // namespace winnow
