// Per-cell void fraction, momentum source, implicit drag coefficient and
// drag-weighted particle velocity (coupling/cell_coupling.hpp), in both
// modes: the paper's sampling sphere at each cell centre (He et al. 2020,
// Eqs. 8, 10-12) and the conservative particle shares. Conservation of solid
// volume and momentum on a non-uniform mesh, simple-cubic lattices against
// 1 - π/6, a brute-force reference of the shares, a single particle by
// hand, periodic images, time averaging, and independence of the thread
// count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <omp.h>
#include <vector>

#include "coupling/cell_coupling.hpp"
#include "coupling/cell_locator.hpp"
#include "core/device_memory.hpp"
#include "coupling/overlap_volume.hpp"
#include "dem/particles.hpp"

using namespace winnow;

namespace {

constexpr double pi = 3.14159265358979323846;

struct Rng {  // splitmix64, fixed seeds
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
};

// A Cartesian mesh given by its cell faces along each axis: centres and
// exact volumes, cells listed x fastest.
struct Mesh {
  std::vector<double> fx, fy, fz;
  std::vector<Vec3> centres;
  std::vector<double> volumes;
  int nx() const { return int(fx.size()) - 1; }
  int ny() const { return int(fy.size()) - 1; }
  int nz() const { return int(fz.size()) - 1; }
  int cell(int i, int j, int k) const { return (k * ny() + j) * nx() + i; }
};

Mesh mesh_from_faces(const std::vector<double>& fx, const std::vector<double>& fy, const std::vector<double>& fz) {
  Mesh m;
  m.fx = fx;
  m.fy = fy;
  m.fz = fz;
  for (int k = 0; k < m.nz(); ++k)
    for (int j = 0; j < m.ny(); ++j)
      for (int i = 0; i < m.nx(); ++i) {
        m.centres.push_back({0.5 * (m.fx[i] + m.fx[i + 1]), 0.5 * (m.fy[j] + m.fy[j + 1]), 0.5 * (m.fz[k] + m.fz[k + 1])});
        m.volumes.push_back((m.fx[i + 1] - m.fx[i]) * (m.fy[j + 1] - m.fy[j]) * (m.fz[k + 1] - m.fz[k]));
      }
  return m;
}

std::vector<double> uniform_faces(int n, double h, double origin = 0.0) {
  std::vector<double> f(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) f[std::size_t(i)] = origin + h * i;
  return f;
}

// Cell widths drawn uniformly from [1 - s, 1 + s] (a non-uniform mesh whose
// neighbouring cells differ in size by up to a factor (1 + s)/(1 - s)).
std::vector<double> random_faces(int n, double s, Rng& rng) {
  std::vector<double> f{0.0};
  for (int i = 0; i < n; ++i) f.push_back(f.back() + rng.uniform(1.0 - s, 1.0 + s));
  return f;
}

// Random sequential addition of non-overlapping spheres of radius r into
// the box [lo, hi] (centres at least r inside), until `count` are placed.
std::vector<Vec3> random_bed(Vec3 lo, Vec3 hi, double r, std::size_t count, Rng& rng) {
  const double cell = 2.0 * r;
  const int gx = int((hi.x - lo.x) / cell) + 1, gy = int((hi.y - lo.y) / cell) + 1, gz = int((hi.z - lo.z) / cell) + 1;
  std::vector<std::vector<int>> grid(std::size_t(gx) * gy * gz);
  std::vector<Vec3> x;
  auto at = [&](Vec3 p, int& i, int& j, int& k) {
    i = int((p.x - lo.x) / cell);
    j = int((p.y - lo.y) / cell);
    k = int((p.z - lo.z) / cell);
  };
  long tries = 0;
  while (x.size() < count) {
    if (++tries > 200000000) throw std::runtime_error("random_bed: too dense");
    const Vec3 p{rng.uniform(lo.x + r, hi.x - r), rng.uniform(lo.y + r, hi.y - r), rng.uniform(lo.z + r, hi.z - r)};
    int i, j, k;
    at(p, i, j, k);
    bool ok = true;
    for (int c = k - 1; c <= k + 1 && ok; ++c)
      for (int b = j - 1; b <= j + 1 && ok; ++b)
        for (int a = i - 1; a <= i + 1 && ok; ++a) {
          if (a < 0 || b < 0 || c < 0 || a >= gx || b >= gy || c >= gz) continue;
          for (int q : grid[(std::size_t(c) * gy + b) * gx + a])
            if (norm2(x[std::size_t(q)] - p) < 4.0 * r * r) {
              ok = false;
              break;
            }
        }
    if (!ok) continue;
    grid[(std::size_t(k) * gy + j) * gx + i].push_back(int(x.size()));
    x.push_back(p);
  }
  return x;
}

struct Bed {
  Particles particles;
  ParticleFluidForces forces;
  std::vector<Vec3> pos, drag, u, v;
  std::vector<double> radius, k;
};

// Uploads spheres with a made-up drag field: K between 1e-3 and 3e-3 kg/s,
// the fluid velocity a smooth field with a mean, the particle velocity
// random, F_d = K (u - v) (a mean drag in every component).
void make_bed(Bed& b, const std::vector<Vec3>& pos, const std::vector<double>& radius, Rng& rng) {
  HostParticles h;
  for (std::size_t i = 0; i < pos.size(); ++i) h.add(pos[i], {0, 0, 0}, radius[i], 2500.0, 0, std::int64_t(i));
  b.pos = pos;
  b.radius = radius;
  b.k.resize(pos.size());
  b.u.resize(pos.size());
  b.v.resize(pos.size());
  b.drag.resize(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const Vec3 x = pos[i];
    b.k[i] = 1e-3 * (1.0 + 2.0 * rng.uniform());
    b.u[i] = {2.0 + 0.5 * std::sin(x.x), -1.0 + 0.3 * std::cos(0.7 * x.y), 0.5 + 0.2 * std::sin(x.x + x.z)};
    b.v[i] = {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)};
    b.drag[i] = b.k[i] * (b.u[i] - b.v[i]);
  }
  h.vel = b.v;
  b.particles.upload(h);
  b.forces.drag_force.assign(b.drag);
  b.forces.drag_coefficient.assign(b.k);
  b.forces.fluid_velocity.assign(b.u);
  b.forces.host_cell.assign(std::vector<int>(pos.size(), 0));
}

// The totals the conservation checks compare are summed in long double:
// a plain sum of 17,000 equal particle volumes drifts by 5e-13 of the total
// (each addition rounds at the scale of the running sum), which would be
// the test's own error, not the coupling's.
double total_volume(const std::vector<double>& radius) {
  long double s = 0.0;
  for (double r : radius) s += sphere_volume(r);
  return double(s);
}

double solid_in_cells(const Mesh& m, const CellCouplingResult::Host& r) {
  long double s = 0.0;
  for (std::size_t c = 0; c < m.volumes.size(); ++c) s += m.volumes[c] * (1.0 - r.void_fraction[c]);
  return double(s);
}

Vec3 long_sum(const std::vector<Vec3>& f, const std::vector<double>* scale = nullptr) {
  long double x = 0, y = 0, z = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double a = scale ? (*scale)[i] : 1.0;
    x += a * f[i].x;
    y += a * f[i].y;
    z += a * f[i].z;
  }
  return {double(x), double(y), double(z)};
}

Vec3 momentum_in_cells(const Mesh& m, const CellCouplingResult::Host& r) { return long_sum(r.source, &m.volumes); }

Vec3 sum_of(const std::vector<Vec3>& f) { return long_sum(f); }

double sum_of_norms(const std::vector<Vec3>& f) {
  double s = 0.0;
  for (const Vec3& x : f) s += norm(x);
  return s;
}

// The particle-shares weights by brute force: nearest centre (lowest index
// on ties), h = ratio L_host, W = (1 - d²/h²)³ over every centre within h,
// normalised; all to the nearest cell when none is within h.
std::vector<std::vector<std::pair<int, double>>> brute_force_shares(const Mesh& m, const std::vector<Vec3>& pos,
                                                                    double ratio, std::size_t& fallbacks) {
  std::vector<std::vector<std::pair<int, double>>> w(pos.size());
  fallbacks = 0;
  for (std::size_t p = 0; p < pos.size(); ++p) {
    int host = 0;
    for (std::size_t c = 1; c < m.centres.size(); ++c)
      if (norm2(pos[p] - m.centres[c]) < norm2(pos[p] - m.centres[std::size_t(host)])) host = int(c);
    const double h = ratio * std::cbrt(6.0 * m.volumes[std::size_t(host)] / pi), h2 = h * h;
    double z = 0.0;
    for (std::size_t c = 0; c < m.centres.size(); ++c) {
      const double d2 = norm2(pos[p] - m.centres[c]);
      if (d2 < h2) {
        const double t = 1.0 - d2 / h2;
        w[p].push_back({int(c), t * t * t});
        z += t * t * t;
      }
    }
    if (z > 0.0) {
      for (auto& e : w[p]) e.second /= z;
    } else {
      w[p] = {{host, 1.0}};
      ++fallbacks;
    }
  }
  return w;
}

// The random-bed case of the conservation tests: a 16 x 16 x 16 mesh of
// random cell widths 0.7-1.3 (neighbours differ by up to 1.86x in width,
// 6.4x in volume), spheres of diameter 0.3 (0.3 of a mean cell) packed at
// solid fraction 0.25 by random sequential addition in the box from 3 to
// 13 mean cells along each axis (three cells clear of the mesh boundary).
struct RandomBedCase {
  Mesh mesh;
  Bed bed;
  RandomBedCase() {
    Rng rng(20240611);
    mesh = mesh_from_faces(random_faces(16, 0.3, rng), random_faces(16, 0.3, rng), random_faces(16, 0.3, rng));
    const double r = 0.15;
    const Vec3 lo{mesh.fx[3], mesh.fy[3], mesh.fz[3]}, hi{mesh.fx[13], mesh.fy[13], mesh.fz[13]};
    const double box = (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
    const std::size_t n = std::size_t(0.25 * box / sphere_volume(r));
    const std::vector<Vec3> pos = random_bed(lo, hi, r, n, rng);
    make_bed(bed, pos, std::vector<double>(pos.size(), r), rng);
  }
};

}  // namespace

// The radius query added to the cell locator: every centre within r of a
// point, each once, against brute force, on a perturbed mesh.
TEST(CellCoupling, RadiusQueryMatchesBruteForce) {
  Rng rng(5);
  std::vector<Vec3> centres;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i)
        centres.push_back({i + 0.5 + rng.uniform(-0.3, 0.3), j + 0.5 + rng.uniform(-0.3, 0.3), k + 0.5 + rng.uniform(-0.3, 0.3)});
  const CellLocator locator(centres);
  // The tree's arrays live where kernels run: query a host copy, so that the
  // test holds on the GPU build too.
  const CellLocatorView dv = locator.view();
  std::vector<Vec3> points(std::size_t(dv.count));
  std::vector<int> cell(std::size_t(dv.count));
  std::vector<unsigned char> axis(std::size_t(dv.count));
  copy_device_to_host(points.data(), dv.points, points.size() * sizeof(Vec3));
  copy_device_to_host(cell.data(), dv.cell, cell.size() * sizeof(int));
  copy_device_to_host(axis.data(), dv.axis, axis.size());
  const CellLocatorView tree{points.data(), cell.data(), axis.data(), dv.count};
  for (int q = 0; q < 3000; ++q) {
    const Vec3 x{rng.uniform(-2, 14), rng.uniform(-2, 14), rng.uniform(-2, 14)};
    const double r = rng.uniform(0.0, 3.0), r2 = r * r;
    std::vector<int> found(centres.size(), 0);
    int count = 0;
    for_each_cell_within(tree, x, r2, [&](int c, double d2) {
      ++found[std::size_t(c)];
      ++count;
      EXPECT_EQ(d2, exact_distance2(x, centres[std::size_t(c)]));
    });
    int expected = 0;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      const bool in = exact_distance2(x, centres[c]) < r2;
      expected += in;
      ASSERT_EQ(found[c], in ? 1 : 0) << "query " << q << " cell " << c;
    }
    ASSERT_EQ(count, expected);
  }
}

// (1) and (2): solid volume and momentum on the non-uniform mesh.
TEST(CellCoupling, ConservationOnANonUniformMesh) {
  RandomBedCase t;
  CellCoupling coupling;
  coupling.set_mesh(t.mesh.centres, t.mesh.volumes);
  const double v_particles = total_volume(t.bed.radius);
  const Vec3 f_particles = sum_of(t.bed.drag);
  const double f_abs = sum_of_norms(t.bed.drag);
  std::printf("  random bed: %zu particles, %zu cells, particle volume %.6f, sum F_d (%.6e, %.6e, %.6e)\n",
              t.bed.pos.size(), t.mesh.volumes.size(), v_particles, f_particles.x, f_particles.y, f_particles.z);

  CellCouplingResult result;
  coupling.compute(CellCouplingMode::particle_shares, t.bed.particles, t.bed.forces, result);
  CellCouplingResult::Host h = result.download();
  EXPECT_EQ(coupling.fallback_particles(), 0u);
  const double solid_shares = solid_in_cells(t.mesh, h);
  const Vec3 m_shares = momentum_in_cells(t.mesh, h);
  const double vol_err_shares = (solid_shares - v_particles) / v_particles;
  const double mom_err_shares = norm(m_shares + f_particles) / norm(f_particles);
  std::printf("  particle_shares: solid volume rel. error %.3e, momentum |sum S V + sum F| / |sum F| %.3e "
              "(/ sum |F| %.3e)\n",
              vol_err_shares, mom_err_shares, norm(m_shares + f_particles) / f_abs);
  EXPECT_LT(std::fabs(vol_err_shares), 1e-12);
  EXPECT_LT(mom_err_shares, 1e-12);

  coupling.compute(CellCouplingMode::sampling_sphere, t.bed.particles, t.bed.forces, result);
  h = result.download();
  const double solid_sphere = solid_in_cells(t.mesh, h);
  const Vec3 m_sphere = momentum_in_cells(t.mesh, h);
  const double vol_err_sphere = (solid_sphere - v_particles) / v_particles;
  const Vec3 dm = m_sphere + f_particles;
  std::printf("  sampling_sphere: solid volume rel. error %+.4f %%, momentum error (%+.4f, %+.4f, %+.4f) %% of "
              "sum F, |.| %.4f %%\n",
              100 * vol_err_sphere, 100 * dm.x / f_particles.x, 100 * dm.y / f_particles.y,
              100 * dm.z / f_particles.z, 100 * norm(dm) / norm(f_particles));
  EXPECT_LT(std::fabs(vol_err_sphere), 0.02);
  // Not conserved, and not meant to be: the measured error is reported above.
  EXPECT_GT(std::fabs(vol_err_sphere), 1e-6);
}

// The shares mode against a brute-force evaluation of its definition, on a
// small non-uniform mesh with particles inside, on and beyond its boundary,
// at support ratios 0.9 (at most a few cells a particle: the second pass
// reuses the first's walk) and 2.5 (over a hundred: more than the 16 pairs
// kept between the passes, so it walks again; asserted from brute force).
class ParticleSharesAtRatio : public ::testing::TestWithParam<double> {};

TEST_P(ParticleSharesAtRatio, MatchBruteForce) {
  Rng rng(77);
  const Mesh mesh = mesh_from_faces(random_faces(6, 0.4, rng), random_faces(5, 0.4, rng), random_faces(7, 0.4, rng));
  std::vector<Vec3> pos;
  std::vector<double> radius;
  pos.reserve(401);
  radius.reserve(401);
  for (int p = 0; p < 400; ++p) {
    pos.push_back({rng.uniform(-0.5, mesh.fx.back() + 0.5), rng.uniform(-0.5, mesh.fy.back() + 0.5),
                   rng.uniform(-0.5, mesh.fz.back() + 0.5)});
    radius.push_back(rng.uniform(0.05, 0.2));
  }
  pos.push_back({mesh.fx.back() + 7.0, 1.0, 1.0});  // far outside: no centre within reach
  radius.push_back(0.1);
  Bed bed;
  make_bed(bed, pos, radius, rng);
  const double ratio = GetParam();
  CellCoupling coupling(CellCouplingSettings{ratio});
  coupling.set_mesh(mesh.centres, mesh.volumes);
  CellCouplingResult result;
  coupling.compute(CellCouplingMode::particle_shares, bed.particles, bed.forces, result);
  const CellCouplingResult::Host h = result.download();

  std::size_t fallbacks = 0;
  const auto w = brute_force_shares(mesh, pos, ratio, fallbacks);
  std::size_t most = 0;
  for (const auto& pairs : w) most = std::max(most, pairs.size());
  if (ratio < 1.0) {
    EXPECT_LE(most, 16u);
  } else {
    EXPECT_GT(most, 16u);
  }
  struct Sums {
    double solid = 0.0, k = 0.0;
    Vec3 f, kv, ku;
  };
  std::vector<Sums> sums(mesh.volumes.size());
  for (std::size_t p = 0; p < pos.size(); ++p)
    for (const auto& [c, wc] : w[p]) {
      Sums& e = sums[std::size_t(c)];
      e.solid += wc * sphere_volume(radius[p]);
      e.f += wc * bed.drag[p];
      e.k += wc * bed.k[p];
      e.kv += wc * bed.k[p] * bed.v[p];
      e.ku += wc * bed.k[p] * bed.u[p];
    }
  EXPECT_EQ(coupling.fallback_particles(), fallbacks);
  EXPECT_GE(fallbacks, 1u);  // the one far outside
  double worst = 0.0;
  for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
    const double v = mesh.volumes[c];
    const Sums& e = sums[c];
    worst = std::fmax(worst, std::fabs(h.void_fraction[c] - (1.0 - e.solid / v)));
    EXPECT_NEAR(h.void_fraction[c], 1.0 - e.solid / v, 1e-13) << c;
    EXPECT_NEAR(h.drag_coefficient[c], e.k / v, 1e-13 * (1.0 + e.k / v)) << c;
    const Vec3 s = (-1.0 / v) * e.f;
    EXPECT_LT(norm(h.source[c] - s), 1e-12 * (1.0 + norm(s))) << c;
    if (e.k > 0.0) {
      const Vec3 vbar = (1.0 / e.k) * e.kv, ubar = (1.0 / e.k) * e.ku;
      EXPECT_LT(norm(h.particle_velocity[c] - vbar), 1e-12) << c;
      // The documented identity: source = -β (ū - v̄), ū the K-weighted fluid velocity at the particles.
      EXPECT_LT(norm(h.source[c] + h.drag_coefficient[c] * (ubar - h.particle_velocity[c])), 1e-12 * (1.0 + norm(s)))
          << c;
    } else {
      EXPECT_EQ(norm(h.particle_velocity[c]), 0.0) << c;
    }
  }
  std::printf("  brute force: %zu fallback particles, up to %zu cells a particle, largest |Δε| %.2e\n", fallbacks,
              most, worst);
}

INSTANTIATE_TEST_SUITE_P(CellCoupling, ParticleSharesAtRatio, ::testing::Values(0.9, 2.5));

// The sampling-sphere mode against a brute-force evaluation of Eqs. 10-12
// over every particle, on a non-uniform mesh with particles of mixed sizes
// inside, on and beyond its boundary (some larger than the smallest cells'
// spheres, so that lenses of every kind occur).
TEST(CellCoupling, SamplingSphereMatchesBruteForce) {
  Rng rng(78);
  const Mesh mesh = mesh_from_faces(random_faces(6, 0.4, rng), random_faces(5, 0.4, rng), random_faces(7, 0.4, rng));
  std::vector<Vec3> pos;
  std::vector<double> radius;
  pos.reserve(600);
  radius.reserve(600);
  for (int p = 0; p < 600; ++p) {
    pos.push_back({rng.uniform(-0.5, mesh.fx.back() + 0.5), rng.uniform(-0.5, mesh.fy.back() + 0.5),
                   rng.uniform(-0.5, mesh.fz.back() + 0.5)});
    radius.push_back(p % 10 == 0 ? rng.uniform(0.3, 0.6) : rng.uniform(0.03, 0.2));
  }
  Bed bed;
  make_bed(bed, pos, radius, rng);
  CellCoupling coupling;
  coupling.set_mesh(mesh.centres, mesh.volumes);
  CellCouplingResult result;
  coupling.compute(CellCouplingMode::sampling_sphere, bed.particles, bed.forces, result);
  const CellCouplingResult::Host h = result.download();
  int partial = 0;
  for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
    const double v = mesh.volumes[c], R = 0.5 * std::cbrt(6.0 * v / pi);
    EXPECT_NEAR(sphere_volume(R), v, 1e-14 * v);  // V(S_c) = V_c (Eq. 8)
    double solid = 0.0, k = 0.0;
    Vec3 f, kv;
    for (std::size_t p = 0; p < pos.size(); ++p) {
      const double lens = sphere_sphere_overlap_volume(R, radius[p], norm(pos[p] - mesh.centres[c]));
      if (lens <= 0.0) continue;
      const double alpha = lens / sphere_volume(radius[p]);
      partial += alpha < 1.0;
      solid += lens;
      f += alpha * bed.drag[p];
      k += alpha * bed.k[p];
      kv += alpha * bed.k[p] * bed.v[p];
    }
    EXPECT_NEAR(h.void_fraction[c], 1.0 - solid / v, 1e-13) << c;
    EXPECT_NEAR(h.drag_coefficient[c], k / v, 1e-13 * (1.0 + k / v)) << c;
    EXPECT_LT(norm(h.source[c] + (1.0 / v) * f), 1e-12 * (1.0 + norm(f) / v)) << c;
    if (k > 0.0) {
      EXPECT_LT(norm(h.particle_velocity[c] - (1.0 / k) * kv), 1e-12) << c;
    }
  }
  EXPECT_GT(partial, 100);
}

// (3): a simple-cubic lattice of touching spheres (spacing d = 1) under
// uniform cubic cells of side 2.5, 3 and 4 d, in cells whose sampling
// sphere and shares support lie inside the lattice. The lattice's solid
// fraction is π/6; ε should be within 3 % of 1 - π/6.
TEST(CellCoupling, SimpleCubicLatticeGivesTheLatticeVoidFraction) {
  const double expected = 1.0 - pi / 6.0;
  for (double side : {2.5, 3.0, 4.0}) {
    const int cells = side == 2.5 ? 10 : (side == 3.0 ? 8 : 6);  // 24 or 25 particle layers
    const int layers = int(std::lround(cells * side));
    const Mesh mesh =
        mesh_from_faces(uniform_faces(cells, side), uniform_faces(cells, side), uniform_faces(cells, side));
    std::vector<Vec3> pos;
    for (int k = 0; k < layers; ++k)
      for (int j = 0; j < layers; ++j)
        for (int i = 0; i < layers; ++i) pos.push_back({i + 0.5, j + 0.5, k + 0.5});
    Rng rng(3);
    Bed bed;
    make_bed(bed, pos, std::vector<double>(pos.size(), 0.5), rng);
    CellCoupling coupling;
    coupling.set_mesh(mesh.centres, mesh.volumes);
    for (CellCouplingMode mode : {CellCouplingMode::sampling_sphere, CellCouplingMode::particle_shares}) {
      CellCouplingResult result;
      coupling.compute(mode, bed.particles, bed.forces, result);
      const std::vector<double> eps = result.void_fraction.to_host();
      double lo = 1e300, hi = -1e300;
      int counted = 0;
      const double reach = 1.2407 * side;  // support radius L (shares); the sphere is half of it
      for (int k = 0; k < cells; ++k)
        for (int j = 0; j < cells; ++j)
          for (int i = 0; i < cells; ++i) {
            const Vec3 c = mesh.centres[std::size_t(mesh.cell(i, j, k))];
            const double edge = layers - 0.5;  // outermost particle centres at 0.5 and layers - 0.5
            if (c.x - reach < 0.5 || c.y - reach < 0.5 || c.z - reach < 0.5 || c.x + reach > edge ||
                c.y + reach > edge || c.z + reach > edge)
              continue;
            const double e = eps[std::size_t(mesh.cell(i, j, k))];
            lo = std::fmin(lo, e);
            hi = std::fmax(hi, e);
            ++counted;
            EXPECT_NEAR(e, expected, 0.03 * expected) << cell_coupling_mode_name(mode) << " side " << side;
          }
      ASSERT_GT(counted, 0);
      std::printf("  cells of %.1f d, %s: %d interior cells, eps %.6f .. %.6f (%+.3f %% .. %+.3f %% of 1 - pi/6)\n",
                  side, cell_coupling_mode_name(mode), counted, lo, hi, 100 * (lo / expected - 1),
                  100 * (hi / expected - 1));
    }
  }
}

// Periodic images: a lattice filling a box periodic in x and y (4 x 4
// cells of 3 d across, 8 layers of cells in z), cells touching the
// periodic faces see the images exactly as bulk cells do.
TEST(CellCoupling, PeriodicImagesAtTheFaces) {
  const double side = 3.0;
  const Mesh mesh = mesh_from_faces(uniform_faces(4, side), uniform_faces(4, side), uniform_faces(8, side));
  std::vector<Vec3> pos;
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i) pos.push_back({i + 0.5, j + 0.5, k + 0.5});
  Rng rng(9);
  Bed bed;
  make_bed(bed, pos, std::vector<double>(pos.size(), 0.5), rng);
  PeriodicBox box;
  box.periodic[0] = box.periodic[1] = true;
  box.lo = {0, 0, 0};
  box.hi = {12, 12, 24};
  CellCoupling coupling;
  coupling.set_mesh(mesh.centres, mesh.volumes);
  for (CellCouplingMode mode : {CellCouplingMode::sampling_sphere, CellCouplingMode::particle_shares}) {
    CellCouplingResult result;
    coupling.compute(mode, bed.particles, bed.forces, result, box);
    const CellCouplingResult::Host h = result.download();
    // Every cell of one z layer sees the same (x, y)-periodic lattice.
    for (int k = 0; k < 8; ++k) {
      const double ref = h.void_fraction[std::size_t(mesh.cell(1, 1, k))];
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          EXPECT_NEAR(h.void_fraction[std::size_t(mesh.cell(i, j, k))], ref, 1e-12)
              << cell_coupling_mode_name(mode) << " " << i << " " << j << " " << k;
    }
    const double mid = h.void_fraction[std::size_t(mesh.cell(0, 0, 4))];
    std::printf("  periodic x, y, %s: mid-height eps %.6f (1 - pi/6 = %.6f)\n", cell_coupling_mode_name(mode), mid,
                1.0 - pi / 6.0);
    if (mode == CellCouplingMode::particle_shares) {
      const double v = total_volume(bed.radius);
      EXPECT_NEAR(solid_in_cells(mesh, h), v, 1e-12 * v);
      const Vec3 f = sum_of(bed.drag);
      EXPECT_LT(norm(momentum_in_cells(mesh, h) + f), 1e-12 * norm(f));
      EXPECT_NEAR(mid, 1.0 - pi / 6.0, 1e-12);  // commensurate lattice: exact in the bulk
    }
  }
}

// (5): one particle by hand.
TEST(CellCoupling, SingleParticleByHand) {
  const Mesh mesh = mesh_from_faces(uniform_faces(5, 1.0), uniform_faces(5, 1.0), uniform_faces(5, 1.0));
  CellCoupling coupling;
  coupling.set_mesh(mesh.centres, mesh.volumes);
  const double r = 0.1, vp = sphere_volume(r), K = 3.0;
  const Vec3 u{1.0, 2.0, 3.0}, v{0.5, 0.0, -1.0}, F = K * (u - v);
  auto load = [&](Vec3 x, Bed& bed) {
    HostParticles h;
    h.add(x, v, r, 2500.0, 0, 0);
    bed.particles.upload(h);
    bed.forces.drag_force.assign({F});
    bed.forces.drag_coefficient.assign({K});
    bed.forces.fluid_velocity.assign({u});
    bed.forces.host_cell.assign({0});
  };
  const int own = mesh.cell(2, 2, 2);

  // At the centre of cell (2, 2, 2). Shares: the cell and its six face
  // neighbours (at distance 1 < h = L = (6/π)^(1/3) = 1.240701; edge
  // neighbours at 1.414 are beyond): t = 1 - 1/L² = 0.350370,
  // W = t³ = 0.043011, own share 1/(1 + 6 W) = 0.794870, each neighbour
  // W/(1 + 6 W) = 0.034188.
  {
    Bed bed;
    load({2.5, 2.5, 2.5}, bed);
    CellCouplingResult res;
    coupling.compute(CellCouplingMode::particle_shares, bed.particles, bed.forces, res);
    const CellCouplingResult::Host h = res.download();
    const double L = std::cbrt(6.0 / pi), t = 1.0 - 1.0 / (L * L), W = t * t * t;
    const double w_own = 1.0 / (1.0 + 6.0 * W), w_face = W / (1.0 + 6.0 * W);
    std::printf("  single particle at a centre: L %.6f, own share %.6f, face share %.6f\n", L, w_own, w_face);
    EXPECT_NEAR(w_own, 0.794870, 1e-6);
    EXPECT_NEAR(w_face, 0.034188, 1e-6);
    double shares = 0.0;
    int receiving = 0;
    for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
      const double w = (1.0 - h.void_fraction[c]) / vp;  // V_c = 1
      shares += w;
      if (w == 0.0) {
        EXPECT_EQ(h.drag_coefficient[c], 0.0);
        EXPECT_EQ(norm(h.source[c]), 0.0);
        EXPECT_EQ(norm(h.particle_velocity[c]), 0.0);
        continue;
      }
      ++receiving;
      const double expect_w = int(c) == own ? w_own : w_face;
      EXPECT_NEAR(w, expect_w, 1e-9) << c;
      EXPECT_NEAR(h.drag_coefficient[c], expect_w * K, 1e-12) << c;  // β = w K / V_c
      EXPECT_LT(norm(h.source[c] + expect_w * F), 1e-12) << c;       // on the fluid: -w F / V_c
      EXPECT_LT(norm(h.particle_velocity[c] - v), 1e-14) << c;       // one particle: its own velocity
    }
    EXPECT_EQ(receiving, 7);
    EXPECT_NEAR(shares, 1.0, 1e-9);
    EXPECT_NEAR(h.drag_coefficient[std::size_t(own)], 2.384609, 1e-6);  // 0.794870 K / V_c, K = 3

    // Sampling sphere: radius L/2 = 0.62 holds the particle whole (α = 1);
    // neighbours' spheres (1 away, 0.62 + 0.1 < 1) miss it.
    coupling.compute(CellCouplingMode::sampling_sphere, bed.particles, bed.forces, res);
    const CellCouplingResult::Host s = res.download();
    for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
      if (int(c) == own) {
        EXPECT_NEAR(s.void_fraction[c], 1.0 - vp, 1e-15);
        EXPECT_NEAR(s.drag_coefficient[c], K, 1e-14);
        EXPECT_LT(norm(s.source[c] + F), 1e-14);
        EXPECT_LT(norm(s.particle_velocity[c] - v), 1e-14);
      } else {
        EXPECT_EQ(s.void_fraction[c], 1.0);
        EXPECT_EQ(s.drag_coefficient[c], 0.0);
        EXPECT_EQ(norm(s.particle_velocity[c]), 0.0);
      }
    }
  }

  // Half-way across the face between cells (2, 2, 2) and (3, 2, 2),
  // x = (3.0, 2.5, 2.5): the two cells at 0.5 get W = (1 - 0.25/L²)³, the
  // eight at sqrt(1.25) get (1 - 1.25/L²)³; the two share equally. Sampling
  // sphere: the particle lies wholly inside both spheres (radius 0.62 at
  // 0.5, 0.62 - 0.1 > 0.5), so α = 1 in each: it is counted twice.
  {
    Bed bed;
    load({3.0, 2.5, 2.5}, bed);
    CellCouplingResult res;
    coupling.compute(CellCouplingMode::particle_shares, bed.particles, bed.forces, res);
    const CellCouplingResult::Host h = res.download();
    const double L2 = std::pow(6.0 / pi, 2.0 / 3.0);
    const double a = std::pow(1.0 - 0.25 / L2, 3), b = std::pow(1.0 - 1.25 / L2, 3);
    const double w_near = a / (2 * a + 8 * b), w_far = b / (2 * a + 8 * b);
    const int right = mesh.cell(3, 2, 2);
    EXPECT_NEAR((1.0 - h.void_fraction[std::size_t(own)]) / vp, w_near, 1e-9);
    EXPECT_NEAR((1.0 - h.void_fraction[std::size_t(right)]) / vp, w_near, 1e-9);
    EXPECT_NEAR((1.0 - h.void_fraction[std::size_t(mesh.cell(2, 3, 2))]) / vp, w_far, 1e-9);
    EXPECT_NEAR(h.drag_coefficient[std::size_t(right)], w_near * K, 1e-12);
    std::printf("  single particle on a face: near share %.6f (x2), far share %.6f (x8), sum %.15f\n", w_near, w_far,
                2 * w_near + 8 * w_far);

    coupling.compute(CellCouplingMode::sampling_sphere, bed.particles, bed.forces, res);
    const CellCouplingResult::Host s = res.download();
    const double R = 0.5 * std::cbrt(6.0 / pi);
    const double alpha = sphere_sphere_overlap_volume(R, r, 0.5) / vp;
    EXPECT_NEAR(s.drag_coefficient[std::size_t(own)], alpha * K, 1e-12);
    EXPECT_NEAR(s.drag_coefficient[std::size_t(right)], alpha * K, 1e-12);
    EXPECT_LT(norm(s.source[std::size_t(right)] + alpha * F), 1e-12);
    EXPECT_LT(norm(s.particle_velocity[std::size_t(right)] - v), 1e-14);
    std::printf("  sampling sphere, particle on a face: alpha %.6f per cell, sum %.6f\n", alpha, 2 * alpha);
  }

  // Far outside the mesh (no centre within its support): the whole
  // particle goes to the nearest cell.
  {
    Bed bed;
    load({12.0, 0.7, 4.2}, bed);
    CellCouplingResult res;
    coupling.compute(CellCouplingMode::particle_shares, bed.particles, bed.forces, res);
    const CellCouplingResult::Host h = res.download();
    EXPECT_EQ(coupling.fallback_particles(), 1u);
    const int nearest = mesh.cell(4, 0, 4);
    for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
      const double w = int(c) == nearest ? 1.0 : 0.0;
      EXPECT_NEAR(h.void_fraction[c], 1.0 - w * vp, 1e-15) << c;
      EXPECT_NEAR(h.drag_coefficient[c], w * K, 1e-15) << c;
    }
  }
}

// Time averaging: accumulate two sub-steps with different drag, average =
// mean of the two single evaluations (v̄ the K-weighted mean).
TEST(CellCoupling, AveragesOverSubSteps) {
  const Mesh mesh = mesh_from_faces(uniform_faces(4, 1.0), uniform_faces(4, 1.0), uniform_faces(4, 1.0));
  Rng rng(11);
  std::vector<Vec3> pos;
  for (int p = 0; p < 200; ++p) pos.push_back({rng.uniform(0.2, 3.8), rng.uniform(0.2, 3.8), rng.uniform(0.2, 3.8)});
  Bed a, b;
  make_bed(a, pos, std::vector<double>(pos.size(), 0.08), rng);
  make_bed(b, pos, std::vector<double>(pos.size(), 0.08), rng);
  CellCoupling coupling;
  coupling.set_mesh(mesh.centres, mesh.volumes);
  CellCouplingResult out;
  EXPECT_THROW(coupling.average(out), std::logic_error);
  for (CellCouplingMode mode : {CellCouplingMode::sampling_sphere, CellCouplingMode::particle_shares}) {
    CellCouplingResult ra, rb, avg;
    coupling.compute(mode, a.particles, a.forces, ra);
    coupling.compute(mode, b.particles, b.forces, rb);
    coupling.reset();
    coupling.accumulate(mode, a.particles, a.forces);
    coupling.accumulate(mode, b.particles, b.forces);
    EXPECT_EQ(coupling.samples(), 2);
    coupling.average(avg);
    const auto ha = ra.download(), hb = rb.download(), hm = avg.download();
    for (std::size_t c = 0; c < mesh.volumes.size(); ++c) {
      EXPECT_NEAR(hm.void_fraction[c], 0.5 * (ha.void_fraction[c] + hb.void_fraction[c]), 1e-14);
      EXPECT_NEAR(hm.drag_coefficient[c], 0.5 * (ha.drag_coefficient[c] + hb.drag_coefficient[c]), 1e-15);
      EXPECT_LT(norm(hm.source[c] - 0.5 * (ha.source[c] + hb.source[c])), 1e-15);
      const double ka = ha.drag_coefficient[c], kb = hb.drag_coefficient[c];
      if (ka + kb > 0.0) {
        const Vec3 vbar = (1.0 / (ka + kb)) * (ka * ha.particle_velocity[c] + kb * hb.particle_velocity[c]);
        EXPECT_LT(norm(hm.particle_velocity[c] - vbar), 1e-12);
      }
    }
  }
}

TEST(CellCoupling, ModeNamesAndBadInput) {
  CellCouplingMode m = CellCouplingMode::sampling_sphere;
  EXPECT_TRUE(parse_cell_coupling_mode("particle_shares", m));
  EXPECT_EQ(m, CellCouplingMode::particle_shares);
  EXPECT_TRUE(parse_cell_coupling_mode("sampling_sphere", m));
  EXPECT_EQ(m, CellCouplingMode::sampling_sphere);
  EXPECT_FALSE(parse_cell_coupling_mode("nearest", m));
  EXPECT_FALSE(parse_cell_coupling_mode(nullptr, m));
  EXPECT_THROW(CellCoupling(CellCouplingSettings{0.0}), std::invalid_argument);
  EXPECT_THROW(CellCoupling(CellCouplingSettings{NAN}), std::invalid_argument);
  CellCoupling coupling;
  EXPECT_THROW(coupling.set_mesh({{0, 0, 0}}, {-1.0}), std::invalid_argument);
  EXPECT_THROW(coupling.set_mesh({{0, 0, 0}}, {1.0, 2.0}), std::invalid_argument);
  Particles p;
  ParticleFluidForces f;
  EXPECT_THROW(coupling.accumulate(CellCouplingMode::particle_shares, p, f), std::logic_error);
  coupling.set_mesh({{0, 0, 0}}, {1.0});
  HostParticles h;
  h.add({0, 0, 0}, {0, 0, 0}, 0.1, 1000.0, 0, 0);
  p.upload(h);
  EXPECT_THROW(coupling.accumulate(CellCouplingMode::particle_shares, p, f), std::invalid_argument);
  // No particles: nothing in any cell.
  Particles none;
  CellCouplingResult r;
  coupling.compute(CellCouplingMode::sampling_sphere, none, f, r);
  EXPECT_EQ(r.void_fraction.to_host()[0], 1.0);
  EXPECT_EQ(r.drag_coefficient.to_host()[0], 0.0);
}

// (4): bitwise the same on 1 and 2 OpenMP threads, both modes, with
// fallback particles and periodic images in play.
TEST(CellCoupling, ThreadCountDoesNotChangeResults) {
  RandomBedCase t;
  // A few particles beyond the mesh (fallbacks) on top of the bed.
  std::vector<Vec3> pos = t.bed.pos;
  std::vector<double> radius = t.bed.radius;
  pos.push_back({t.mesh.fx.back() + 5.0, 2.0, 3.0});
  pos.push_back({-6.0, -6.0, 8.0});
  radius.push_back(0.15);
  radius.push_back(0.15);
  Rng rng(1);
  Bed bed;
  make_bed(bed, pos, radius, rng);
  PeriodicBox box;
  box.periodic[1] = true;
  box.lo = {0, 0, 0};
  box.hi = {0, t.mesh.fy.back(), 0};
  auto run = [&](CellCouplingMode mode, const PeriodicBox& b, int threads, std::size_t& fallbacks) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    CellCoupling coupling;
    coupling.set_mesh(t.mesh.centres, t.mesh.volumes);
    CellCouplingResult r;
    coupling.compute(mode, bed.particles, bed.forces, r, b);
    fallbacks = coupling.fallback_particles();
    omp_set_num_threads(saved);
    return r.download();
  };
  for (CellCouplingMode mode : {CellCouplingMode::sampling_sphere, CellCouplingMode::particle_shares})
    for (bool periodic : {false, true}) {
      std::size_t f1 = 0, f2 = 0;
      const auto a = run(mode, periodic ? box : PeriodicBox{}, 1, f1);
      const auto b = run(mode, periodic ? box : PeriodicBox{}, 2, f2);
      const std::size_t m = t.mesh.volumes.size();
      EXPECT_EQ(0, std::memcmp(a.void_fraction.data(), b.void_fraction.data(), m * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(a.drag_coefficient.data(), b.drag_coefficient.data(), m * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(a.source.data(), b.source.data(), m * sizeof(Vec3)));
      EXPECT_EQ(0, std::memcmp(a.particle_velocity.data(), b.particle_velocity.data(), m * sizeof(Vec3)));
      EXPECT_EQ(f1, f2);
      if (mode == CellCouplingMode::particle_shares) {
        EXPECT_EQ(f1, 2u) << periodic;
      }
    }
}

