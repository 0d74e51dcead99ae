#pragma once
// Builders for DEM verification tests: materials, walls and small scenes.
#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "dem/dem_system.hpp"
#include "dem/time_step.hpp"

namespace winnow::test {

constexpr double pi = 3.14159265358979323846;

inline Material material(double young, double poisson, double density, double restitution, double friction,
                         double rolling_friction = 0.0) {
  Material m;
  m.name = "m";
  m.young_modulus = young;
  m.poisson_ratio = poisson;
  m.density = density;
  m.restitution = restitution;
  m.friction = friction;
  m.rolling_friction = rolling_friction;
  return m;
}

// A wall that does not deform: its compliance drops out of 1/E* and 1/G*.
inline Material rigid_like(const Material& partner) {
  Material m = partner;
  m.young_modulus = 1e40;
  return m;
}

inline Wall plane(Vec3 point, Vec3 normal, int material) {
  Wall w;
  w.kind = WallKind::plane;
  w.point = point;
  w.normal = normal;
  w.material = material;
  return w;
}

// A 2 half_u x 2 half_v rectangle centred at c in the plane z = c.z (normal +z).
inline Wall rectangle_z(Vec3 c, double half_u, double half_v, int material) {
  Wall w;
  w.kind = WallKind::bounded_plane;
  w.point = c;
  w.normal = {0, 0, 1};
  w.axis_u = {1, 0, 0};
  w.axis_v = {0, 1, 0};
  w.half_u = half_u;
  w.half_v = half_v;
  w.material = material;
  return w;
}

// Total linear momentum, and the sum of |m v| as the scale its error is judged by.
struct Momentum {
  Vec3 total;
  double scale = 0.0;
};
inline Momentum momentum(const HostParticles& p) {
  Momentum m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    m.total += p.mass[i] * p.vel[i];
    m.scale += p.mass[i] * norm(p.vel[i]);
  }
  return m;
}

// The two states' positions, velocities, spins and forces are the same bits
// (restarts, rebuilds and kernel variants that must change nothing).
inline bool same_particle_bits(const HostParticles& a, const HostParticles& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a.pos[i], &b.pos[i], sizeof(Vec3)) || std::memcmp(&a.vel[i], &b.vel[i], sizeof(Vec3)) ||
        std::memcmp(&a.omega[i], &b.omega[i], sizeof(Vec3)) || std::memcmp(&a.force[i], &b.force[i], sizeof(Vec3)))
      return false;
  return true;
}

// The largest force and torque of b and the largest difference a makes to
// each, particle by particle (a list variant against a fresh build).
struct ForceDifference {
  double largest = 0.0, worst = 0.0, largest_torque = 0.0, worst_torque = 0.0;
};
inline ForceDifference force_difference(const HostParticles& a, const HostParticles& b) {
  ForceDifference d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d.largest = std::fmax(d.largest, norm(b.force[i]));
    d.largest_torque = std::fmax(d.largest_torque, norm(b.torque[i]));
    d.worst = std::fmax(d.worst, norm(a.force[i] - b.force[i]));
    d.worst_torque = std::fmax(d.worst_torque, norm(a.torque[i] - b.torque[i]));
  }
  return d;
}

inline double sphere_mass(double density, double r) { return density * 4.0 / 3.0 * pi * r * r * r; }

struct Scene {
  std::vector<Material> materials;
  std::vector<PairOverride> overrides;
  std::vector<Wall> walls;
  HostParticles particles;
  DemSettings settings;

  Scene() {
    settings.gravity = {0, 0, 0};
    settings.skin = 0.0;
  }
  void add_sphere(Vec3 x, Vec3 v, double r, int mat = 0, Vec3 w = {}) {
    particles.add(x, v, r, materials.at(std::size_t(mat)).density, mat, std::int64_t(particles.size()));
    particles.omega.back() = w;
  }
  DemSystem make() const {
    DemSettings s = settings;
    if (s.skin <= 0.0) {
      double rmax = 0.0;
      for (double r : particles.radius) rmax = std::fmax(rmax, r);
      s.skin = 0.5 * rmax;
    }
    return DemSystem(particles, walls, materials, overrides, s);
  }
};

// Frictional spheres of 2 mm with elastic-plastic rolling, an n x n x n
// lattice (spacing 4.4 mm) with random velocities up to 0.05 m/s per axis
// (seeded), falling in a box of six planes (the top at z = top): contacts
// with history, wall contacts and list rebuilds all happen.
inline Scene lattice_in_a_box(int n, unsigned seed, double top) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.6, 0.5, 0.05));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  s.settings.gravity = {0, 0, -9.81};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const double r = 2e-3, spacing = 4.4e-3;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.add_sphere({spacing * (i + 0.5), spacing * (j + 0.5), spacing * (k + 0.5)}, {u(rng), u(rng), u(rng)}, r);
  for (Vec3 nrm : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane({0, 0, 0}, nrm, 0));
    s.walls.push_back(plane({n * spacing, n * spacing, top}, nrm, 0));
  }
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], r);
  s.settings.skin = 0.4e-3;
  return s;
}

// Elastic Hertz impact at relative normal speed v (Johnson 1985):
// d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), F_max = 4/3 E* sqrt(R*) d_max^(3/2),
// t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
struct HertzImpact {
  double max_overlap, max_force, duration;
};
inline HertzImpact hertz_impact(double m_eff, double r_eff, double e_star, double v) {
  HertzImpact h;
  h.max_overlap = std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  h.max_force = 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(h.max_overlap, 1.5);
  h.duration = 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
  return h;
}

// Contact history of every touching pair, keyed by the pair's particle ids
// and oriented as seen from the smaller id.
inline std::map<std::pair<std::int64_t, std::int64_t>, ContactHistory> history_by_ids(DemSystem& sys) {
  const HostParticles p = sys.particles().download();  // list order
  const std::vector<int> rows = sys.neighbors().row_start.to_host();
  const std::vector<int> partner = sys.neighbors().partner.to_host();
  const std::vector<Vec3> shear = sys.neighbors().shear.to_host();
  const std::vector<Vec3> rolling = sys.neighbors().rolling_spring.to_host();
  std::map<std::pair<std::int64_t, std::int64_t>, ContactHistory> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const std::int64_t a = p.id[i], b = p.id[std::size_t(partner[std::size_t(k)])];
      // Rolling springs are held only for the elastic-plastic model.
      ContactHistory h{shear[std::size_t(k)], rolling.empty() ? Vec3{} : rolling[std::size_t(k)]};
      if (norm2(h.shear) == 0.0) continue;
      if (a > b) {  // as seen from the particle with the smaller id
        h.shear = -h.shear;
        h.rolling_torque = -h.rolling_torque;
      }
      out[{std::min(a, b), std::max(a, b)}] = h;
    }
  return out;
}

}  // namespace winnow::test
