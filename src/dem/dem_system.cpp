#include "dem/dem_system.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <set>
#include <stdexcept>

#include "core/stage_timer.hpp"
#include "dem/integrator.hpp"
#include "dem/outlet_removal.hpp"
#include "dem/particle_gather.hpp"

namespace winnow {

DemSystem::DemSystem(HostParticles particles, std::vector<Wall> walls, std::vector<Material> materials,
                     const std::vector<PairOverride>& overrides, const DemSettings& settings)
    : settings_(settings), materials_(std::move(materials)), walls_initial_(std::move(walls)),
      walls_(walls_initial_), list_(settings.skin, settings.periodic, settings.neighbor_levels,
            uses_rolling_springs(overrides, settings.contact.rolling)) {
  if (settings_.time_step <= 0.0) throw std::invalid_argument("DEM time step must be > 0");
  if (settings_.skin <= 0.0) throw std::invalid_argument("neighbour skin must be > 0");
  if (settings_.outlets.size() > 254) throw std::invalid_argument("at most 254 outlets are supported");
  outlets_device_.assign(settings_.outlets);
  outlet_totals_.count.assign(settings_.outlets.size(), 0);
  outlet_totals_.mass.assign(settings_.outlets.size(), 0.0);
  const std::vector<PairProperties> pairs = pair_table(materials_, overrides, settings_.contact.rolling);
  const double r_max = largest_radius(particles);
  check_cohesive_pairs(pairs, r_max);
  uniform_law_ = uniform_law_of(pairs.data(), pairs.size());
  pair_table_.assign(pairs);
  for (const Wall& w : walls_) walls_move_ = walls_move_ || w.motion.moves();
  for (const TriangleMesh& m : settings_.meshes)
    if (m.material < 0 || m.material >= int(materials_.size()))
      throw std::invalid_argument(fmt::format("mesh \"{}\" uses material index {}, but there are {} materials",
                                              m.name, m.material, materials_.size()));
  bool list_triangles = settings_.mesh_triangle_lists && !settings_.meshes.empty() && !settings_.periodic.any();
  for (const TriangleMesh& m : settings_.meshes) list_triangles = list_triangles && !m.motion.moves();
  // Listed triangles reach radius + skin (a particle moves less than half
  // the skin between builds), so the bins must too.
  if (!settings_.meshes.empty()) meshes_ = MeshWalls(settings_.meshes, r_max + (list_triangles ? settings_.skin : 0.0));
  settings_.meshes.clear();  // MeshWalls holds them now
  if (list_triangles) wall_contacts_.list_mesh_triangles(meshes_.view());
  place_walls(0.0);
  for (Vec3& x : particles.pos) x = settings_.periodic.wrap(x);
  for (std::int64_t id : particles.id) next_id_ = std::max(next_id_, id + 1);
  particles_.upload(particles);
  particles = HostParticles{};  // on the device now
  for (const InsertionSpec& spec : settings_.insertions) inserters_.emplace_back(spec);
  wall_contacts_.reset(particles_.size(), int(walls_.size()), !meshes_.empty(), list_.keeps_rolling_springs());
  list_.rebuild(particles_, walls_for_list());
  insert_due_particles();    // fills due at t = 0
  compute_forces(0.0, 0.0);  // F(t = 0) without advancing any spring
}

// The wall contacts as the list's builds, appends and compactions use them:
// the meshes' view is handed over each time, so that a copy of the system
// lists against its own meshes, not the original's.
WallContacts& DemSystem::walls_for_list() {
  if (wall_contacts_.lists_mesh_triangles()) wall_contacts_.list_mesh_triangles(meshes_.view());
  return wall_contacts_;
}

ForceContext DemSystem::context(double dt, double half_kick) {
  return ForceContext{pair_table_.data(), int(materials_.size()), walls_device_.data(), wall_contacts_.view(),
                      meshes_.view(),     settings_.contact,      settings_.gravity,    settings_.periodic,
                      dt,                 half_kick,              cohesive_,            uniform_law_};
}

// JKR pairs (docs/dem-physics.md, "JKR cohesion"): Hertz's normal law only,
// no triangle meshes, and a breaking gap the neighbour list's skin covers
// (a held pair at a gap stays listed only while the gap is below the skin).
void DemSystem::check_cohesive_pairs(const std::vector<PairProperties>& pairs, double r_max) {
  const std::size_t n = materials_.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const PairProperties& p = pairs[a * n + b];
      if (p.cohesion != CohesionModel::jkr) continue;
      cohesive_ = true;
      if (p.normal_model != NormalModel::hertz)
        throw std::invalid_argument(fmt::format("materials \"{}\" and \"{}\": JKR cohesion needs the Hertz normal law",
                                                materials_[a].name, materials_[b].name));
      for (const TriangleMesh& m : settings_.meshes)
        if (m.material == int(a) || m.material == int(b))
          throw std::invalid_argument(fmt::format(
              "mesh \"{}\": JKR cohesion with triangle meshes is not supported (materials \"{}\" and \"{}\")",
              m.name, materials_[a].name, materials_[b].name));
      // R* is at most the largest radius (a sphere on a wall); the gap grows as R*^(1/3).
      const double gap = contact_reach(p, r_max);
      if (!(gap < settings_.skin))
        throw std::invalid_argument(fmt::format(
            "materials \"{}\" and \"{}\": a JKR contact of spheres of radius {:.3g} m breaks at a gap of {:.3g} m, "
            "not less than the neighbour skin {:.3g} m; use a larger [neighbor] skin",
            materials_[a].name, materials_[b].name, r_max, gap, settings_.skin));
    }
}

void DemSystem::place_walls(double t) {
  for (std::size_t k = 0; k < walls_.size(); ++k) walls_[k] = place_wall(walls_initial_[k], t);
  walls_device_.assign(walls_);
  wall_contacts_.set_walls(walls_, walls_move_);
  meshes_.place(t);
}

// The largest sphere there is or may be inserted: what the mesh bins allow for.
double DemSystem::largest_radius(const HostParticles& particles) const {
  double r = 0.0;
  for (double ri : particles.radius) r = std::max(r, ri);
  for (const InsertionSpec& spec : settings_.insertions) r = std::max(r, spec.size.max_radius());
  return r;
}

void DemSystem::compute_forces(double dt_history, double half_kick) {
  ForceContext c = context(dt_history, half_kick);
  if (keep_wall_load_) {
    wall_force_.resize(particles_.size());  // every entry written by the sum below
    c.wall_force = wall_force_.data();
  }
  timed(timing_, timings_.pair_forces, [&] { compute_pair_forces(particles_, list_, c); });
  timed(timing_, timings_.wall_forces_and_sum, [&] { sum_particle_forces(particles_, list_, c); });
  if (keep_wall_load_ && dt_history > 0.0) wall_impulse_ += dt_history * total_wall_force();
}

void DemSystem::keep_wall_load(bool on) {
  keep_wall_load_ = on;
  wall_impulse_ = Vec3{};
  if (!on) wall_force_.release();
}

Vec3 DemSystem::total_wall_force() const { return total_force(wall_force_.data(), particles_.size()); }

void DemSystem::step() {
  const double dt = settings_.time_step;
  if (!inserters_.empty()) timed(timing_, timings_.insertion, [&] { insert_due_particles(); });
  timed(timing_, timings_.integration, [&] {
    kick_and_drift(particles_, dt, settings_.periodic);
    // Walls take their positions at t + dt with the particles.
    if (walls_move_ || meshes_.any_moving()) place_walls(time_ + dt);
  });
  if (!settings_.outlets.empty()) timed(timing_, timings_.outlets, [&] { remove_outlet_particles(); });
  timed(timing_, timings_.neighbour_list, [&] {
    if (list_.needs_rebuild(particles_)) list_.rebuild(particles_, walls_for_list());
  });
  if (force_hook_) force_hook_();
  compute_forces(dt, 0.5 * dt);  // ends with the second half kick
  time_ += dt;
  ++steps_;
  timings_.steps += timing_;
}

void DemSystem::recompute_forces() {
  if (force_hook_) force_hook_();
  compute_forces(0.0, 0.0);
}

void DemSystem::set_time_step(double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("DEM time step must be > 0");
  settings_.time_step = dt;
}

void DemSystem::run(long steps) {
  for (long s = 0; s < steps; ++s) step();
}

void DemSystem::remove_outlet_particles() {
  const std::size_t n = particles_.size();
  if (n == 0) return;
  flag_outlet_particles(particles_, outlets_device_, flags_, outlet_hit_);
  if (!outlet_hit_.raised()) return;  // one 4-byte copy on most steps
  outlet_hit_.clear();
  // Rare: tally on the host, in index order, only the particles taken.
  std::vector<std::uint8_t> taken;
  std::vector<double> mass;
  gather_flagged(particles_, flags_, taken, mass, gather_);
  for (std::size_t k = 0; k < taken.size(); ++k) {
    ++outlet_totals_.count[taken[k] - 1u];
    outlet_totals_.mass[taken[k] - 1u] += mass[k];
  }
  remove_flagged(taken.size());
}

bool DemSystem::insert_due_particles() {
  bool any_due = false;
  for (const Inserter& ins : inserters_) any_due = any_due || ins.due(time_);
  if (!any_due) return false;
  // Only the spheres near each inserter cross to the host (and one scalar,
  // the largest radius); the spheres added in this call are on the host.
  const double on_device = largest_particle_radius(particles_);
  HostParticles added;
  for (Inserter& ins : inserters_) {
    if (!ins.due(time_)) continue;
    double largest = on_device;
    for (double r : added.radius) largest = std::max(largest, r);
    Vec3 lo, hi;
    ins.neighbourhood(largest, lo, hi);
    HostParticles near = particles_in_box(particles_, lo, hi, gather_);
    near.pos.insert(near.pos.end(), added.pos.begin(), added.pos.end());  // later inserters avoid these too
    near.radius.insert(near.radius.end(), added.radius.begin(), added.radius.end());
    const HostParticles batch = ins.insert(time_, near, next_id_, walls_, &meshes_, 1000, largest);
    next_id_ += std::int64_t(batch.size());
    added.append(batch);
  }
  if (added.size() == 0) return false;
  const std::size_t n_old = particles_.size();
  particles_.append(added);
  wall_contacts_.grow(particles_.size());
  list_.append_particles(particles_, walls_for_list(), n_old);  // a build only if many come at once
  return true;
}

void DemSystem::remove_flagged(std::size_t count) {
  list_.drop_particles(particles_, walls_for_list(), flags_.data(), count);
}

void DemSystem::remove_particles(const std::vector<std::int64_t>& ids) {
  const std::vector<std::int64_t> current = particles_.id.to_host();
  const std::set<std::int64_t> doomed(ids.begin(), ids.end());
  std::vector<std::uint8_t> flags(current.size(), 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < current.size(); ++i)
    if (doomed.count(current[i])) {
      flags[i] = 1;
      ++count;
    }
  if (count == 0) return;
  flags_.assign(flags);
  remove_flagged(count);
}

DemState DemSystem::save() const {
  DemState s;
  s.time = time_;
  s.steps = steps_;
  s.time_step = settings_.time_step;
  s.particles = particles_.download();
  s.list = list_.save();
  s.walls = wall_contacts_.save();
  s.outlet_count = outlet_totals_.count;
  s.outlet_mass = outlet_totals_.mass;
  s.next_id = next_id_;
  for (const Wall& w : walls_) s.wall_positions.insert(s.wall_positions.end(), {w.point, w.lo, w.hi});
  for (const Inserter& ins : inserters_) s.insertion_states.push_back(ins.state());
  return s;
}

DemStateView DemSystem::state_view() const {
  DemStateView v;
  v.time = time_;
  v.steps = steps_;
  v.time_step = settings_.time_step;
  v.next_id = next_id_;
  view_particles(v, particles_);
  list_.add_to(v);
  wall_contacts_.add_to(v);
  v.outlet_count.assign(outlet_totals_.count.begin(), outlet_totals_.count.end());
  v.outlet_mass = outlet_totals_.mass;
  for (const Wall& w : walls_) v.wall_positions.insert(v.wall_positions.end(), {w.point, w.lo, w.hi});
  for (const Inserter& ins : inserters_) v.insertion_states.push_back(ins.state());
  return v;
}

void DemSystem::restore(const DemState& s) {
  if (s.walls.n_walls != int(walls_.size()))
    throw std::invalid_argument(fmt::format("the checkpoint has {} walls, the case {}", s.walls.n_walls, walls_.size()));
  if (s.time_step != settings_.time_step)
    throw std::invalid_argument(fmt::format("the checkpoint was written with time step {:.6g} s, the case now gives "
                                            "{:.6g} s; a restart must keep the time step",
                                            s.time_step, settings_.time_step));
  for (int m : s.particles.material)
    if (m < 0 || m >= int(materials_.size()))
      throw std::invalid_argument(fmt::format("the checkpoint uses material index {} but the case defines {} materials",
                                              m, materials_.size()));
  if (s.outlet_count.size() != settings_.outlets.size() || s.outlet_mass.size() != settings_.outlets.size())
    throw std::invalid_argument(fmt::format("the checkpoint has {} outlets, the case {}", s.outlet_count.size(),
                                            settings_.outlets.size()));
  if (s.insertion_states.size() != inserters_.size())
    throw std::invalid_argument(fmt::format("the checkpoint has {} insertions, the case {}",
                                            s.insertion_states.size(), inserters_.size()));
  for (std::size_t k = 0; k < inserters_.size(); ++k) inserters_[k].set_state(s.insertion_states[k]);
  next_id_ = s.next_id;
  if (s.wall_positions.size() != 3 * walls_.size())
    throw std::invalid_argument("the checkpoint's wall positions do not match the case's walls");
  place_walls(s.time);  // the pose is a function of time (rigid_motion.hpp)
  const std::size_t n = s.particles.size();
  outlet_totals_.count = s.outlet_count;
  outlet_totals_.mass = s.outlet_mass;
  particles_.upload(s.particles);
  list_.restore(s.list, n);
  wall_contacts_.restore(s.walls, n);
  time_ = s.time;
  steps_ = s.steps;
}

void DemSystem::rebuild_neighbor_list() { list_.rebuild(particles_, walls_for_list()); }

Diagnostics DemSystem::diagnostics() { return measure(particles_, list_, context(0.0, 0.0)); }

HostParticles DemSystem::particles_by_id() const {
  const HostParticles sorted = particles_.download();
  const std::vector<std::size_t> index = sorted.index_by_id();
  HostParticles out;
  out.pos.reserve(sorted.size());
  for (std::size_t k : index) {
    if (k == std::size_t(-1)) continue;
    out.pos.push_back(sorted.pos[k]);
    out.vel.push_back(sorted.vel[k]);
    out.omega.push_back(sorted.omega[k]);
    out.force.push_back(sorted.force[k]);
    out.torque.push_back(sorted.torque[k]);
    if (!sorted.ext_force.empty()) out.ext_force.push_back(sorted.ext_force[k]);
    if (!sorted.ext_torque.empty()) out.ext_torque.push_back(sorted.ext_torque[k]);
    out.radius.push_back(sorted.radius[k]);
    out.mass.push_back(sorted.mass[k]);
    out.material.push_back(sorted.material[k]);
    out.id.push_back(sorted.id[k]);
  }
  return out;
}

}  // namespace winnow
