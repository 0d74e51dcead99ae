#include "dem/diagnostics.hpp"

#include "core/algorithms.hpp"

namespace winnow {

namespace {

struct DiagnosticsOp {
  WINNOW_HD Diagnostics operator()(const Diagnostics& a, const Diagnostics& b) const {
    Diagnostics s;
    s.kinetic_energy = a.kinetic_energy + b.kinetic_energy;
    s.elastic_energy = a.elastic_energy + b.elastic_energy;
    s.potential_energy = a.potential_energy + b.potential_energy;
    s.max_overlap_ratio = fmax(a.max_overlap_ratio, b.max_overlap_ratio);
    s.max_speed = fmax(a.max_speed, b.max_speed);
    s.particle_contacts = a.particle_contacts + b.particle_contacts;
    s.wall_contacts = a.wall_contacts + b.wall_contacts;
    s.mass = a.mass + b.mass;
    s.momentum = a.momentum + b.momentum;
    return s;
  }
};

struct ParticleDiagnostics {
  ParticleView v;
  const int* rows;
  const int* part;
  const std::uint8_t* touching;
  ForceContext c;

  // A contact counts while the spheres overlap, or, for a cohesive pair
  // that touched, while it holds at a gap (contact_reach).
  WINNOW_HD_INLINE static bool counts(double overlap, bool was_touching, const PairProperties& p, double r_eff,
                                      bool cohesive) {
    if (overlap > 0.0) return true;
    return cohesive && was_touching && overlap > -contact_reach(p, r_eff);
  }

  WINNOW_HD Diagnostics operator()(std::size_t i) const {
    Diagnostics d;
    const double m = v.mass[i], r = v.radius[i];
    const double speed2 = norm2(v.vel[i]);
    d.kinetic_energy = 0.5 * m * speed2 + 0.5 * (0.4 * m * r * r) * norm2(v.omega[i]);
    d.potential_energy = -m * dot(c.gravity, v.pos[i]);
    d.max_speed = sqrt(speed2);
    d.mass = m;
    d.momentum = m * v.vel[i];
    const PairProperties* props = c.pair_table + std::size_t(v.material[i]) * c.n_materials;
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const int j = part[k];
      const double rj = v.radius[j];
      const double overlap = r + rj - norm(c.periodic.minimum_image(v.pos[i] - v.pos[j]));
      const PairProperties& pp = props[v.material[j]];
      const double r_eff = r * rj / (r + rj);
      if (!counts(overlap, touching[k] != 0, pp, r_eff, c.cohesive)) continue;
      ++d.particle_contacts;
      d.elastic_energy += contact_elastic_energy(pp, r_eff, overlap);
      d.max_overlap_ratio = fmax(d.max_overlap_ratio, overlap / (2.0 * fmin(r, rj)));
    }
    const int slot = c.wall_contacts.slot[i];  // -1: no wall within reach
    for (int w = 0; slot >= 0 && w < c.wall_contacts.n_walls; ++w) {
      Vec3 n;
      double overlap;
      const PairProperties& pp = props[c.walls[w].material];
      const double reach = c.cohesive ? contact_reach(pp, r) : 0.0;
      if (!wall_contact(c.walls[w], v.pos[i], r + reach, n, overlap)) continue;
      overlap -= reach;
      const bool was_touching = w < 64 && (c.wall_contacts.active[slot] >> w & 1u);
      if (!counts(overlap, was_touching, pp, r, c.cohesive)) continue;
      ++d.wall_contacts;
      d.elastic_energy += contact_elastic_energy(pp, r, overlap);
      d.max_overlap_ratio = fmax(d.max_overlap_ratio, overlap / (2.0 * r));
    }
    return d;
  }
};

}  // namespace

Diagnostics measure(Particles& p, NeighborList& list, const ForceContext& ctx) {
  if (p.size() == 0) return {};
  return transform_reduce_index(p.size(), ParticleDiagnostics{p.view(), list.row_start.data(), list.partner.data(),
                                                                    list.touching.data(), ctx},
                                Diagnostics{}, DiagnosticsOp{});
}

}  // namespace winnow
