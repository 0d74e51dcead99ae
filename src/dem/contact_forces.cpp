#include "dem/contact_forces.hpp"

#include "core/parallel_for.hpp"

namespace winnow {

void compute_pair_forces(Particles& p, NeighborList& list, const ForceContext& ctx) {
  const ParticleView v = p.view();
  const int* rows = list.row_start.data();
  const int* part = list.partner.data();
  ContactHistory* hist = list.history.data();
  Vec3* pf = list.pair_force.data();
  Vec3* pa = list.pair_arm.data();
  Vec3* pr = list.pair_rolling.data();
  const ForceContext c = ctx;
  parallel_for(v.n, [=] WINNOW_HD(std::size_t i) {
    const Vec3 xi = v.pos[i];
    const double ri = v.radius[i];
    const PairProperties* props_i = c.pair_table + std::size_t(v.material[i]) * c.n_materials;
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const int j = part[k];
      const Vec3 d = xi - v.pos[j];
      const double rsum = ri + v.radius[j];
      const double dist2 = norm2(d);
      if (dist2 >= rsum * rsum) {
        hist[k] = ContactHistory{};
        pf[k] = Vec3{};
        pa[k] = Vec3{};
        pr[k] = Vec3{};
        continue;
      }
      const double dist = sqrt(dist2);
      const Vec3 n = (1.0 / dist) * d;
      const ContactGeometry g = pair_geometry(n, rsum - dist, v.vel[i], v.vel[j], v.omega[i], v.omega[j], ri,
                                              v.radius[j], v.mass[i], v.mass[j]);
      const ContactForce f = hertz_mindlin(g, props_i[v.material[j]], c.settings, c.dt, hist[k]);
      pf[k] = f.normal_force + f.tangential_force;
      pa[k] = -cross(n, f.tangential_force);
      pr[k] = f.rolling_torque;
    }
  });
}

void sum_particle_forces(Particles& p, NeighborList& list, const ForceContext& ctx) {
  const ParticleView v = p.view();
  const int* rows = list.row_start.data();
  const int* rev_rows = list.reverse_start.data();
  const int* rev = list.reverse_pair.data();
  const Vec3* pf = list.pair_force.data();
  const Vec3* pa = list.pair_arm.data();
  const Vec3* pr = list.pair_rolling.data();
  const ForceContext c = ctx;
  const std::size_t n = v.n;
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const double ri = v.radius[i];
    Vec3 f = v.mass[i] * c.gravity + v.ext_force[i];
    Vec3 t = v.ext_torque[i];
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      f += pf[k];
      t += ri * pa[k] + pr[k];
    }
    for (int q = rev_rows[i]; q < rev_rows[i + 1]; ++q) {
      const int k = rev[q];
      f -= pf[k];
      t += ri * pa[k] - pr[k];
    }
    for (int w = 0; w < c.n_walls; ++w) {
      ContactHistory& h = c.wall_history[std::size_t(w) * n + i];
      Vec3 nrm;
      double overlap;
      if (!wall_contact(c.walls[w], v.pos[i], ri, nrm, overlap)) {
        h = ContactHistory{};
        continue;
      }
      const ContactGeometry g = wall_geometry(nrm, overlap, v.vel[i], v.omega[i], ri, v.mass[i]);
      const PairProperties& props =
          c.pair_table[std::size_t(v.material[i]) * c.n_materials + c.walls[w].material];
      const ContactForce cf = hertz_mindlin(g, props, c.settings, c.dt, h);
      f += cf.normal_force + cf.tangential_force;
      t += ri * -cross(nrm, cf.tangential_force) + cf.rolling_torque;
    }
    v.force[i] = f;
    v.torque[i] = t;
  });
}

}  // namespace winnow
