#pragma once
// Contact forces for one step: pair contacts over the neighbour list, then a
// per-particle sum of pair forces, wall contacts, gravity and the external
// force hook. Both kernels write only their own outputs, so the result does
// not depend on the number of threads.
#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/pair_properties.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"
#include "dem/wall_contacts.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct ForceContext {
  const PairProperties* pair_table;  // n_materials x n_materials
  int n_materials;
  const Wall* walls;
  WallContactsView wall_contacts;
  MeshWallsView meshes;  // used when wall_contacts.mesh_slots is set
  ContactSettings settings;
  Vec3 gravity;
  PeriodicBox periodic;
  double dt;  // spring increments use this; 0 evaluates forces without advancing history
  double half_kick;  // > 0: apply the second half kick of this length once the force is summed
  // Some pair is cohesive (JKR): contacts that touched may hold at a gap.
  // Resolved once per run, so other runs pay one predicted branch per pair
  // that has just parted.
  bool cohesive = false;
  // The law every pair shares, if one does (contact_law.hpp, UniformLaw):
  // the kernels are then the ones compiled for it.
  UniformLaw uniform_law = UniformLaw::any;
  // Per particle, when set: the force its walls and meshes exert on it in
  // this evaluation (DemSystem's wall load; null: not kept).
  Vec3* wall_force = nullptr;
};

// Pair contacts: each particle's own row summed into its force/torque, the
// partners' shares written beside their pairs (force_on_j, torque_on_j).
void compute_pair_forces(Particles& p, NeighborList& list, const ForceContext& ctx);
// Completes each particle's force/torque: its partners' shares (through the
// reverse order), walls, gravity, hook;
// then applies the second Verlet half kick if ctx.half_kick > 0.
void sum_particle_forces(Particles& p, NeighborList& list, const ForceContext& ctx);
// The sum of n forces (the walls' load, ForceContext::wall_force) in a
// fixed order of chunks: the same on any thread count.
Vec3 total_force(const Vec3* f, std::size_t n);

// Geometry of a sphere-sphere contact seen from i (partner j), for the law.
WINNOW_HD_INLINE ContactGeometry pair_geometry(Vec3 n, double overlap, Vec3 vi, Vec3 vj, Vec3 wi, Vec3 wj,
                                               double ri, double rj, double mi, double mj) {
  ContactGeometry g;
  g.normal = n;
  g.overlap = overlap;
  g.contact_velocity = vi - vj - cross(ri * wi + rj * wj, n);
  g.relative_omega = wi - wj;
  // R* = ri rj / (ri + rj) and m* = mi mj / (mi + mj) from one division
  // (a division costs as much as a dozen products in the pair kernel).
  const double r_sum = ri + rj, m_sum = mi + mj;
  const double inv = 1.0 / (r_sum * m_sum);
  g.r_eff = (ri * rj) * (m_sum * inv);
  g.m_eff = (mi * mj) * (r_sum * inv);
  g.inertia_i = 1.4 * mi * ri * ri;  // I + m r^2 with I = 2/5 m r^2
  g.inertia_j = 1.4 * mj * rj * rj;
  return g;
}

// Geometry of a sphere-wall contact: the wall is of infinite radius and
// mass; its surface moves at v_wall at the contact point and turns at w_wall.
WINNOW_HD_INLINE ContactGeometry wall_geometry(Vec3 n, double overlap, Vec3 v, Vec3 w, double r, double m,
                                               Vec3 v_wall, Vec3 w_wall) {
  ContactGeometry g;
  g.normal = n;
  g.overlap = overlap;
  g.contact_velocity = v - cross(r * w, n) - v_wall;
  g.relative_omega = w - w_wall;
  g.r_eff = r;
  g.m_eff = m;
  g.inertia_i = 1.4 * m * r * r;
  g.inertia_j = 0.0;  // the wall does not turn
  return g;
}

}  // namespace winnow
