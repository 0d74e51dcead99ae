#include "dem/dem_state_view.hpp"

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
  const NeighborListState& l = s.list;
  v.pos_at_build = StateArray::of(l.pos_at_build);
  v.row_start = StateArray::of(l.row_start);
  v.partner = StateArray::of(l.partner);
  v.reverse_start = StateArray::of(l.reverse_start);
  v.reverse_pair = StateArray::of(l.reverse_pair);
  v.reverse_slot = StateArray::of(l.reverse_slot);
  v.partner_id = StateArray::of(l.partner_id);
  v.shear = StateArray::of(l.shear);
  v.rolling_spring = StateArray::of(l.rolling_spring);
  v.force_on_j = StateArray::of(l.force_on_j);
  v.torque_on_j = StateArray::of(l.torque_on_j);
  v.touching = StateArray::of(l.touching);
  v.wall_history = StateArray::of(s.walls.history);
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
