#pragma once
// The DEM solver: particles, walls, materials, neighbour list and the
// velocity-Verlet step that ties the kernels together.
#include <functional>
#include <vector>

#include "dem/contact_forces.hpp"
#include "dem/dem_state_view.hpp"
#include "dem/diagnostics.hpp"
#include "dem/insertion.hpp"
#include "dem/material.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/outlets.hpp"
#include "dem/particle_gather.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct DemSettings {
  double time_step = 0.0;  // s, > 0
  Vec3 gravity{0.0, 0.0, -9.81};
  double skin = 0.0;       // m, neighbour-list skin, > 0
  ContactSettings contact;
  PeriodicBox periodic;    // none by default
  std::vector<Outlet> outlets;  // at most 254
  std::vector<InsertionSpec> insertions;
  std::vector<TriangleMesh> meshes;  // triangle-mesh walls
  int neighbor_levels = 0;  // neighbour-search grid levels at most; 0: from the sizes, 1: one level (bins of the largest size)
  // Static meshes (none moves, no periodic axis): list each particle's
  // nearby triangles at each neighbour-list build instead of looking up the
  // mesh grid every step (MeshNearTriangles; the same results, bit for bit).
  // false: the grid's lookup every step (tests compare the two).
  bool mesh_triangle_lists = true;
};

// Wall-clock seconds of the parts of the DEM step, when timing is on
// (stage_timer.hpp): the paper's breakdown (He et al. 2020, Fig. 7) as the
// kernels are fused here. The wall contacts are summed in the same
// per-particle kernel as the partners' shares of the pair forces, gravity and the
// second half kick, so they are timed together. The force hook is not
// timed here: its owner (a coupling) times its own parts.
struct DemTimings {
  double insertion = 0.0;       // feeds, their neighbour-list rebuilds included
  double outlets = 0.0;         // outlet flags and removals, their rebuilds included
  double integration = 0.0;     // first half kick and drift, moving walls placed
  double neighbour_list = 0.0;  // displacement check and rebuilds (sort, bins, pair search, history carry)
  double pair_forces = 0.0;     // particle-particle contacts over the list
  double wall_forces_and_sum = 0.0;  // partners' shares, walls and meshes, gravity, second half kick
  long steps = 0;
  double total() const {
    return insertion + outlets + integration + neighbour_list + pair_forces + wall_forces_and_sum;
  }
};

class DemSystem {
 public:
  // Takes the particles by value: a caller that moves them in has its copy
  // released once they are on the device, before the neighbour list is
  // built (a large bed's peak of memory).
  DemSystem(HostParticles particles, std::vector<Wall> walls, std::vector<Material> materials,
            const std::vector<PairOverride>& overrides, const DemSettings& settings);

  // One velocity-Verlet step of length time_step().
  void step();
  void run(long steps);
  // Called every step once the particles have moved and the neighbour list
  // is current, before the forces are summed: where a coupling sets the
  // particles' external forces (their order may have changed since the
  // last call). Empty: none.
  void set_force_hook(std::function<void()> hook) { force_hook_ = std::move(hook); }
  // Re-evaluates the forces at the current state (hook included) without
  // advancing any spring: after external forces changed between steps.
  void recompute_forces();
  // Changes the step (a coupling's sub-step, Eq. 13 of He et al. 2020);
  // throws std::invalid_argument if it is not positive.
  void set_time_step(double dt);
  // Re-sorts the particles and rebuilds the neighbour list now (it is
  // otherwise rebuilt only when some particle has moved half the skin).
  void rebuild_neighbor_list();
  // Takes the particles with these ids out of the simulation (unknown ids
  // are ignored); the others keep their contacts.
  void remove_particles(const std::vector<std::int64_t>& ids);

  double time() const { return time_; }
  long step_count() const { return steps_; }
  double time_step() const { return settings_.time_step; }
  const DemSettings& settings() const { return settings_; }
  const std::vector<Material>& materials() const { return materials_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const MeshWalls& meshes() const { return meshes_; }
  Particles& particles() { return particles_; }
  const NeighborList& neighbors() const { return list_; }
  const WallContacts& wall_contacts() const { return wall_contacts_; }
  const OutletTotals& outlet_totals() const { return outlet_totals_; }
  // The load of the walls and meshes: once kept, the impulse all of them
  // together exert on the particles is summed over every step from then on
  // (F(t + dt) dt a step, the force velocity Verlet's second half kick
  // takes), so a mean force over an interval is the difference of two
  // impulses over its length. Costs a force per particle and a sum a step.
  void keep_wall_load(bool on);
  Vec3 wall_impulse() const { return wall_impulse_; }  // N s since keep_wall_load(true)
  const std::vector<Inserter>& inserters() const { return inserters_; }
  Diagnostics diagnostics();
  // Times the parts of every step from now on (DemTimings), or stops.
  void enable_timing(bool on) { timing_ = on; }
  const DemTimings& timings() const { return timings_; }
  // The whole evolving state (checkpoints), and continuing from such a
  // state: the run then proceeds bit for bit as the one that saved it.
  // restore() throws std::invalid_argument if the state does not fit this
  // system (walls, time step).
  DemState save() const;
  // The same state without copying it, for a checkpoint writer to stream
  // from the device arrays (valid until the system next changes).
  DemStateView state_view() const;
  void restore(const DemState& s);
  // Particle state copied to the host, in id order.
  HostParticles particles_by_id() const;

 private:
  ForceContext context(double dt, double half_kick);
  WallContacts& walls_for_list();
  void remove_outlet_particles();
  // Adds the particles the inserters owe by now; true if any were added.
  bool insert_due_particles();
  // Drops the particles flagged non-zero in flags_ (`count` of them).
  void remove_flagged(std::size_t count);
  void compute_forces(double dt_history, double half_kick);
  Vec3 total_wall_force() const;
  // Puts the walls and meshes where their prescribed motion has them at t.
  void place_walls(double t);
  double largest_radius(const HostParticles& particles) const;
  void check_cohesive_pairs(const std::vector<PairProperties>& pairs, double r_max);

  DemSettings settings_;
  std::vector<Material> materials_;
  std::vector<Wall> walls_initial_;  // at t = 0; walls_ is where they are now
  std::vector<Wall> walls_;
  DeviceArray<PairProperties> pair_table_;
  bool cohesive_ = false;  // some pair is JKR (ForceContext::cohesive)
  UniformLaw uniform_law_ = UniformLaw::any;  // ForceContext::uniform_law
  DeviceArray<Wall> walls_device_;
  bool walls_move_ = false;  // some wall moves: positions updated every step
  MeshWalls meshes_;
  DeviceArray<Outlet> outlets_device_;
  DeviceArray<std::uint8_t> flags_;  // outlets: 0 stays, k + 1 taken by outlet k
  DeviceFlag outlet_hit_;            // some particle is in an outlet this step
  GatherScratch gather_;
  OutletTotals outlet_totals_;
  std::vector<Inserter> inserters_;
  std::int64_t next_id_ = 0;  // ids are never reused, also after removals
  WallContacts wall_contacts_;
  Particles particles_;
  NeighborList list_;
  double time_ = 0.0;
  long steps_ = 0;
  std::function<void()> force_hook_;
  bool timing_ = false;
  DemTimings timings_;
  bool keep_wall_load_ = false;
  DeviceArray<Vec3> wall_force_;  // per particle, the last evaluation's (kept only then)
  Vec3 wall_impulse_;
};

}  // namespace winnow
