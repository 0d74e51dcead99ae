#include "dem/contact_forces.hpp"

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "dem/integrator.hpp"
#include "dem/mesh_contact.hpp"

namespace winnow {

namespace {

// Callers test first that the run is cohesive and the contact touched
// last step (ForceContext::cohesive, the touching flag or mask), so other
// runs neither call these nor load the partner's material for pairs apart.

// A cohesive pair apart (dist >= r_i + r_j) whose contact still holds:
// within its breaking gap (contact_reach).
WINNOW_HD_INLINE bool held_apart(const PairProperties& p, double ri, double rj, double dist2) {
  const double reach = ri + rj + contact_reach(p, ri * rj / (ri + rj));
  return dist2 < reach * reach;
}

// A cohesive contact of sphere (x, r) with a wall it no longer overlaps:
// it holds within its breaking gap, with a negative overlap.
WINNOW_HD_INLINE bool held_at_wall(const Wall& w, const PairProperties& p, Vec3 x, double r, Vec3& n,
                                   double& overlap) {
  const double reach = contact_reach(p, r);
  if (!(reach > 0.0) || !wall_contact(w, x, r + reach, n, overlap)) return false;
  overlap -= reach;
  return true;
}

// The properties of particle i's contact with a wall.
WINNOW_HD_INLINE const PairProperties& wall_pair(const ForceContext& c, const ParticleView& v, std::size_t i,
                                                 const Wall& w) {
  return c.pair_table[std::size_t(v.material[i]) * c.n_materials + w.material];
}

// Particle i's contacts with the walls, its springs and touched-walls mask
// in `slot`: adds their forces and torques to f and t.
template <UniformLaw U>
WINNOW_HD_INLINE void add_wall_contacts(const ForceContext& c, const ParticleView& v, std::size_t i,
                                        std::size_t slot, Vec3& f, Vec3& t) {
  const WallContactsView wc = c.wall_contacts;
  const double ri = v.radius[i];
  const std::uint64_t was_active = wc.active[slot];
  const bool cohesive = U == UniformLaw::any && c.cohesive;  // a uniform law has no cohesion
  std::uint64_t active = 0;
  for (int w = 0; w < wc.n_walls; ++w) {
    const std::size_t k = slot * std::size_t(wc.n_walls) + std::size_t(w);
    ContactHistory h{wc.shear[k], wc.rolling ? wc.rolling[k] : Vec3{}};
    const std::uint64_t bit = w < 64 ? (std::uint64_t(1) << w) : 0;
    const Wall& wall = c.walls[w];
    Vec3 nrm;
    double overlap;
    bool touches = wall_contact(wall, v.pos[i], ri, nrm, overlap);
    if (!touches && cohesive && (was_active & bit))
      touches = held_at_wall(wall, wall_pair(c, v, i, wall), v.pos[i], ri, nrm, overlap);
    if (!touches) {
      if (bit == 0 || (was_active & bit)) {
        wc.shear[k] = Vec3{};
        if (wc.rolling) wc.rolling[k] = Vec3{};
      }
      continue;
    }
    active |= bit;
    const Vec3 at = v.pos[i] - (ri - overlap) * nrm;  // the contact point on the wall
    const ContactGeometry g = wall_geometry(nrm, overlap, v.vel[i], v.omega[i], ri, v.mass[i],
                                            wall_surface_velocity(wall, at), wall_angular_velocity(wall));
    const ContactForce cf = contact_force<U>(g, wall_pair(c, v, i, wall), c.settings, c.dt, h);
    wc.shear[k] = h.shear;
    if (wc.rolling) wc.rolling[k] = h.rolling_torque;
    f += cf.normal_force + cf.tangential_force;
    t += ri * -cross(nrm, cf.tangential_force) + cf.rolling_torque;
  }
  wc.active[slot] = active;
}

}  // namespace

// The pair kernel for the run's uniform law U (or `any`). A template of
// external linkage: CUDA's extended lambdas may not live in functions of
// internal linkage.
template <UniformLaw U>
void compute_pair_forces_as(Particles& p, NeighborList& list, const ForceContext& ctx) {
  const ParticleView v = p.view();
  const int* rows = list.row_start.data();
  const int* part = list.partner.data();
  Vec3* shear = list.shear.data();
  Vec3* rolling = list.rolling_spring.data();
  Vec3* fj = list.force_on_j.data();
  Vec3* tj = list.torque_on_j.data();
  std::uint8_t* touching = list.touching.data();
  const ForceContext c = ctx;
  const bool rolling_spring = list.keeps_rolling_springs();
  parallel_for(v.n, [=] WINNOW_HD(std::size_t i) {
    const Vec3 xi = v.pos[i];
    const double ri = v.radius[i];
    const PairProperties* props_i = c.pair_table + std::size_t(v.material[i]) * c.n_materials;
    const bool cohesive = U == UniformLaw::any && c.cohesive;  // a register: the stores below may alias the closure
    Vec3 f_sum, t_sum;  // i's own row, summed here; partners get slots
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const int j = part[k];
      const Vec3 d = c.periodic.minimum_image(xi - v.pos[j]);
      const double rsum = ri + v.radius[j];
      const double dist2 = norm2(d);
      if (dist2 >= rsum * rsum &&
          !(cohesive && touching[k] && held_apart(props_i[v.material[j]], ri, v.radius[j], dist2))) {
        if (touching[k]) {  // contact just ended: springs and forces go to zero
          shear[k] = fj[k] = tj[k] = Vec3{};
          if (rolling_spring) rolling[k] = Vec3{};
          touching[k] = 0;
        }
        continue;
      }
      touching[k] = 1;
      const double dist = sqrt(dist2);
      const Vec3 n = (1.0 / dist) * d;
      const ContactGeometry g = pair_geometry(n, rsum - dist, v.vel[i], v.vel[j], v.omega[i], v.omega[j], ri,
                                              v.radius[j], v.mass[i], v.mass[j]);
      ContactHistory h{shear[k], rolling_spring ? rolling[k] : Vec3{}};
      const ContactForce f = contact_force<U>(g, props_i[v.material[j]], c.settings, c.dt, h);
      shear[k] = h.shear;
      if (rolling_spring) rolling[k] = h.rolling_torque;
      // F_t acts at i's contact point -R_i n and, reversed, at j's +R_j n:
      // both torques are -R n x F_t; the rolling torque is opposite on j.
      const Vec3 arm = -cross(n, f.tangential_force);
      const Vec3 force = f.normal_force + f.tangential_force;
      f_sum += force;
      t_sum += ri * arm + f.rolling_torque;
      fj[k] = -force;
      tj[k] = v.radius[j] * arm - f.rolling_torque;
    }
    v.force[i] = f_sum;
    v.torque[i] = t_sum;
  });
}

template <UniformLaw U>
void sum_particle_forces_as(Particles& p, NeighborList& list, const ForceContext& ctx) {
  const ParticleView v = p.view();
  const int* rev_rows = list.reverse_start.data();
  const Vec3* fj = list.force_on_j.data();
  const Vec3* tj = list.torque_on_j.data();
  const int* rev_pair = list.reverse_pair.data();
  const ForceContext c = ctx;
  const std::size_t n = v.n;
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const double ri = v.radius[i];
    // force/torque hold i's own pair row, summed by compute_pair_forces.
    Vec3 f = v.force[i] + v.mass[i] * c.gravity;
    Vec3 t = v.torque[i];
    if (v.ext_force) f += v.ext_force[i];
    if (v.ext_torque) t += v.ext_torque[i];
    // Every slot is read, the zeros of pairs apart too: testing `touching`
    // first mispredicts about half the time and costs more than it saves.
    for (int q = rev_rows[i]; q < rev_rows[i + 1]; ++q) {
      const int k = rev_pair[q];
      f += fj[k];
      t += tj[k];
    }
    const WallContactsView wc = c.wall_contacts;
    // The walls' part, as the difference it makes: summing it apart first
    // would change the force's rounding, and keeping the load must not
    // change the run.
    const Vec3 without_walls = f;
    // A particle without a slot has no wall within reach until the next rebuild.
    const int slot = wc.slot[i];
    if (slot >= 0) add_wall_contacts<U>(c, v, i, std::size_t(slot), f, t);
    if (wc.mesh_slots) {
      const MeshParticle mp{v.pos[i], v.vel[i], v.omega[i], ri, v.mass[i],
                            c.pair_table + std::size_t(v.material[i]) * c.n_materials};
      const ListedTriangles near = wc.mesh_near.start
                                       ? ListedTriangles{wc.mesh_near.triangles, wc.mesh_near.start[i], wc.mesh_near.start[i + 1], true}
                                       : ListedTriangles{};
      add_mesh_contacts(c.meshes, wc.mesh_slots + kMeshContactSlots * i, mp, near, c.settings, c.dt, f, t);
    }
    if (c.wall_force) c.wall_force[i] = f - without_walls;
    v.force[i] = f;
    v.torque[i] = t;
    if (c.half_kick > 0.0) half_kick(v.vel[i], v.omega[i], f, t, v.mass[i], ri, c.half_kick);
  });
}

// The run's uniform law, resolved once (DemSystem), picks the kernels'
// instantiation: with one law for every pair no contact chooses its model.
template <template <UniformLaw> class Kernel>
void with_law(UniformLaw law, Particles& p, NeighborList& list, const ForceContext& ctx) {
  switch (law) {
    case UniformLaw::hertz_mindlin: return Kernel<UniformLaw::hertz_mindlin>::run(p, list, ctx);
    case UniformLaw::hertz_mindlin_cdt: return Kernel<UniformLaw::hertz_mindlin_cdt>::run(p, list, ctx);
    case UniformLaw::hertz_mindlin_epsd: return Kernel<UniformLaw::hertz_mindlin_epsd>::run(p, list, ctx);
    default: return Kernel<UniformLaw::any>::run(p, list, ctx);
  }
}

template <UniformLaw U>
struct PairForces {
  static void run(Particles& p, NeighborList& list, const ForceContext& ctx) { compute_pair_forces_as<U>(p, list, ctx); }
};
template <UniformLaw U>
struct ParticleForces {
  static void run(Particles& p, NeighborList& list, const ForceContext& ctx) { sum_particle_forces_as<U>(p, list, ctx); }
};

void compute_pair_forces(Particles& p, NeighborList& list, const ForceContext& ctx) {
  with_law<PairForces>(ctx.uniform_law, p, list, ctx);
}

void sum_particle_forces(Particles& p, NeighborList& list, const ForceContext& ctx) {
  with_law<ParticleForces>(ctx.uniform_law, p, list, ctx);
}

Vec3 total_force(const Vec3* f, std::size_t n) {
  return transform_reduce_index(
      n, [=] WINNOW_HD(std::size_t i) { return f[i]; }, Vec3{}, [] WINNOW_HD(Vec3 a, Vec3 b) { return a + b; });
}

}  // namespace winnow
