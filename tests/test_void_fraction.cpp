// Particle void fraction (He et al. 2020, Eq. 10) and its geometry: lens,
// cap and ball-polyhedron volumes against Monte Carlo integration and exact
// values, the coupling bins against brute force, each particle's void
// fraction in a random packing against an independent Monte-Carlo estimate,
// simple-cubic lattices in the bulk, at a plane wall and in a box corner,
// periodic images, and independence of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <omp.h>
#include <set>
#include <utility>
#include <vector>

#include "coupling/overlap_volume.hpp"
#include "coupling/particle_bins.hpp"
#include "coupling/particle_void_fraction.hpp"
#include "dem/particles.hpp"

using namespace winnow;

namespace {

constexpr double pi = 3.14159265358979323846;

// splitmix64: a small, fast, fixed-seed generator for the Monte-Carlo checks.
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  // Uniform in the ball of radius r about c (rejection from the cube).
  Vec3 in_ball(Vec3 c, double r) {
    for (;;) {
      const Vec3 u{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
      if (norm2(u) < 1.0) return c + r * u;
    }
  }
  Vec3 unit() {
    const Vec3 u = in_ball({0, 0, 0}, 1.0);
    const double l = norm(u);
    return l > 1e-3 ? (1.0 / l) * u : unit();
  }
};

// A Monte-Carlo estimate of a volume: value and standard error.
struct Estimate {
  double value, sigma;
};
Estimate fraction_of(double volume, long hits, long n) {
  const double p = double(hits) / double(n);
  return {volume * p, volume * std::sqrt(p * (1.0 - p) / double(n))};
}

// |exact - estimate| within 5 standard errors (and a rounding floor for the
// cases where the estimate has no variance).
void expect_within_mc(double exact, Estimate e, double floor, const char* what) {
  const double z = e.sigma > 0.0 ? (exact - e.value) / e.sigma : 0.0;
  std::printf("  %-44s exact %.8f  MC %.8f +- %.1e  (z = %+.2f)\n", what, exact, e.value, e.sigma, z);
  EXPECT_LE(std::fabs(exact - e.value), 5.0 * e.sigma + floor) << what;
}

// Monte-Carlo volume of ball(R) ∩ half-spaces {n·x <= h} (centre at 0).
Estimate mc_ball_halfspaces(double R, const std::vector<HalfSpace>& hs, long n, std::uint64_t seed) {
  Rng rng(seed);
  long hits = 0;
  for (long s = 0; s < n; ++s) {
    const Vec3 x = rng.in_ball({0, 0, 0}, R);
    bool in = true;
    for (const HalfSpace& h : hs) in = in && dot(h.n, x) <= h.h;
    hits += in;
  }
  return fraction_of(sphere_volume(R), hits, n);
}

double ball_halfspaces(double R, const std::vector<HalfSpace>& hs) {
  return ball_halfspaces_volume(R, hs.data(), int(hs.size()));
}

Vec3 unit(Vec3 v) { return (1.0 / norm(v)) * v; }

HostParticles spheres(const std::vector<Vec3>& x, const std::vector<double>& r) {
  HostParticles h;
  for (std::size_t i = 0; i < x.size(); ++i) h.add(x[i], {0, 0, 0}, r[i], 2500.0, 0, std::int64_t(i));
  return h;
}

std::vector<double> void_fractions(const HostParticles& h, const std::vector<Wall>& walls, const PeriodicBox& box,
                                   VoidFractionSettings settings = {}) {
  Particles p;
  p.upload(h);
  ParticleVoidFraction vf(settings);
  DeviceArray<double> eps;
  vf.compute(p, walls, box, eps);
  return eps.to_host();
}

Wall plane_wall(Vec3 point, Vec3 normal) {
  Wall w;
  w.kind = WallKind::plane;
  w.point = point;
  w.normal = normal;
  return w;
}

// A box container: six planes with inward normals.
std::vector<Wall> box_container(Vec3 lo, Vec3 hi) {
  return {plane_wall(lo, {1, 0, 0}),  plane_wall(hi, {-1, 0, 0}), plane_wall(lo, {0, 1, 0}),
          plane_wall(hi, {0, -1, 0}), plane_wall(lo, {0, 0, 1}),  plane_wall(hi, {0, 0, -1})};
}

// Random sequential addition of non-overlapping spheres (radii uniform in
// [r_lo, r_hi]) with centres in [lo, hi]^3.
HostParticles random_packing(int n, double lo, double hi, double r_lo, double r_hi, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> x;
  std::vector<double> r;
  long tries = 0;
  while (int(x.size()) < n && tries < 50000000) {
    ++tries;
    const double ri = rng.uniform(r_lo, r_hi);
    const Vec3 xi{rng.uniform(lo + ri, hi - ri), rng.uniform(lo + ri, hi - ri), rng.uniform(lo + ri, hi - ri)};
    bool free = true;
    for (std::size_t j = 0; j < x.size() && free; ++j) free = norm(xi - x[j]) >= ri + r[j];
    if (!free) continue;
    x.push_back(xi);
    r.push_back(ri);
  }
  EXPECT_EQ(int(x.size()), n) << "random sequential addition did not place every sphere";
  return spheres(x, r);
}

// Simple-cubic lattice of spheres of diameter d at lo + (i + 1/2) d.
HostParticles lattice(int nx, int ny, int nz, double d, Vec3 lo = {0, 0, 0}) {
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        x.push_back(lo + Vec3{(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d});
        r.push_back(0.5 * d);
      }
  return spheres(x, r);
}

// Void fraction of a sampling sphere of diameter 3d centred on a particle of
// an infinite simple-cubic lattice of spacing d: 7 spheres inside (the
// particle and its 6 face neighbours at d), lenses of the 12 at d√2 and
// the 8 at d√3 (those at 2d just touch it). Also, computed independently
// (a Python sum over the lattice): 0.44709621462744376.
double simple_cubic_bulk(double d) {
  const double R = 1.5 * d, r = 0.5 * d;
  const double solid = 7.0 * sphere_volume(r) + 12.0 * sphere_sphere_overlap_volume(R, r, std::sqrt(2.0) * d) +
                       8.0 * sphere_sphere_overlap_volume(R, r, std::sqrt(3.0) * d);
  return 1.0 - solid / sphere_volume(R);
}

}  // namespace

// ---------------------------------------------------------------------------
// Geometry

TEST(VoidFractionGeometry, LensMatchesMonteCarlo) {
  struct Case {
    double R, r, d;
  };
  const Case cases[] = {{1.5, 0.5, 1.2}, {1.5, 0.5, 1.9}, {1.5, 0.5, 1.01}, {1.0, 1.0, 1.0}, {1.0, 1.0, 0.3},
                        {1.0, 0.7, 0.5}, {0.4, 1.3, 1.5}, {2.0, 0.3, 1.95}};
  std::uint64_t seed = 1;
  for (const Case& c : cases) {
    // Uniform points in the smaller sphere; the fraction inside the larger.
    const bool r_small = c.r <= c.R;
    const double rs = r_small ? c.r : c.R, rl = r_small ? c.R : c.r;
    const Vec3 cs{c.d, 0, 0}, cl{0, 0, 0};
    Rng rng(seed++);
    const long n = 2000000;
    long hits = 0;
    for (long s = 0; s < n; ++s) hits += norm2(rng.in_ball(cs, rs) - cl) < rl * rl;
    char what[96];
    std::snprintf(what, sizeof what, "lens R=%.2f r=%.2f d=%.2f", c.R, c.r, c.d);
    expect_within_mc(sphere_sphere_overlap_volume(c.R, c.r, c.d), fraction_of(sphere_volume(rs), hits, n), 0.0, what);
    // Symmetric in the two radii.
    EXPECT_DOUBLE_EQ(sphere_sphere_overlap_volume(c.R, c.r, c.d), sphere_sphere_overlap_volume(c.r, c.R, c.d));
  }
}

TEST(VoidFractionGeometry, LensLimits) {
  const double R = 1.5, r = 0.5;
  // Touching and apart: nothing in common; just inside touching: almost nothing.
  EXPECT_EQ(sphere_sphere_overlap_volume(R, r, R + r), 0.0);
  EXPECT_EQ(sphere_sphere_overlap_volume(R, r, 5.0), 0.0);
  const double eps = 1e-6;
  const double near = sphere_sphere_overlap_volume(R, r, R + r - eps);
  EXPECT_GT(near, 0.0);
  EXPECT_LT(near, 1e-11);
  // Contained (internally touching and deeper): the smaller sphere's volume,
  // and the lens formula meets it continuously.
  EXPECT_DOUBLE_EQ(sphere_sphere_overlap_volume(R, r, R - r), sphere_volume(r));
  EXPECT_DOUBLE_EQ(sphere_sphere_overlap_volume(R, r, 0.0), sphere_volume(r));
  EXPECT_DOUBLE_EQ(sphere_sphere_overlap_volume(r, R, 0.3), sphere_volume(r));
  EXPECT_NEAR(sphere_sphere_overlap_volume(R, r, R - r + eps), sphere_volume(r), 1e-5);
  // Equal spheres: V = π (4R + d)(2R - d)² / 12; at d = R it is 5πR³/12.
  for (double a : {0.5, 1.0, 2.0}) {
    EXPECT_NEAR(sphere_sphere_overlap_volume(a, a, a), 5.0 * pi * a * a * a / 12.0, 1e-14 * a * a * a);
    EXPECT_DOUBLE_EQ(sphere_sphere_overlap_volume(a, a, 0.0), sphere_volume(a));
  }
}

TEST(VoidFractionGeometry, CapMatchesMonteCarlo) {
  const double R = 1.5;
  std::uint64_t seed = 100;
  for (double h : {-1.2, -0.5, 0.0, 0.4, 1.1, 1.45}) {
    Rng rng(seed++);
    const long n = 2000000;
    long hits = 0;
    for (long s = 0; s < n; ++s) hits += rng.in_ball({0, 0, 0}, R).z > h;
    char what[96];
    std::snprintf(what, sizeof what, "cap R=%.2f h=%+.2f", R, h);
    expect_within_mc(spherical_cap_volume(R, h), fraction_of(sphere_volume(R), hits, n), 0.0, what);
    EXPECT_NEAR(spherical_cap_volume(R, h) + sphere_halfspace_volume(R, h), sphere_volume(R), 1e-14);
  }
  EXPECT_EQ(spherical_cap_volume(R, R), 0.0);
  EXPECT_EQ(spherical_cap_volume(R, 2 * R), 0.0);
  EXPECT_DOUBLE_EQ(spherical_cap_volume(R, -R), sphere_volume(R));
  EXPECT_DOUBLE_EQ(spherical_cap_volume(R, 0.0), 0.5 * sphere_volume(R));
  EXPECT_DOUBLE_EQ(sphere_halfspace_volume(R, R), sphere_volume(R));
}

TEST(VoidFractionGeometry, BallInPlanesExactCases) {
  const double R = 1.3, V = sphere_volume(R);
  const double tol = 1e-13 * V;
  // No planes; planes that miss the ball; a plane that leaves nothing.
  EXPECT_NEAR(ball_halfspaces(R, {}), V, tol);
  EXPECT_NEAR(ball_halfspaces(R, {{{1, 0, 0}, R}, {{0, -1, 0}, 5.0}}), V, tol);
  EXPECT_EQ(ball_halfspaces(R, {{{1, 0, 0}, -R}}), 0.0);
  // One plane: the ball less a cap, either side.
  EXPECT_NEAR(ball_halfspaces(R, {{unit({1, 2, 3}), 0.4}}), V - spherical_cap_volume(R, 0.4), tol);
  EXPECT_NEAR(ball_halfspaces(R, {{unit({1, 2, 3}), -0.4}}), spherical_cap_volume(R, 0.4), tol);
  // Octant: three orthogonal planes through the centre.
  EXPECT_NEAR(ball_halfspaces(R, {{{1, 0, 0}, 0}, {{0, 1, 0}, 0}, {{0, 0, 1}, 0}}), V / 8, tol);
  // Wedges of dihedral angle α through the centre: V α / 2π.
  for (double alpha : {pi / 3, pi / 2, 0.75 * pi, 0.9 * pi}) {
    const Vec3 n1{0, -1, 0}, n2{-std::sin(alpha), std::cos(alpha), 0};  // wedge from the +x axis to angle α
    EXPECT_NEAR(ball_halfspaces(R, {{n1, 0}, {n2, 0}}), V * alpha / (2 * pi), tol) << alpha;
  }
  // A slab |z| <= h: the ball less two caps (opposite planes never meet).
  EXPECT_NEAR(ball_halfspaces(R, {{{0, 0, 1}, 0.3}, {{0, 0, -1}, 0.5}}),
              V - spherical_cap_volume(R, 0.3) - spherical_cap_volume(R, 0.5), tol);
  // A repeated plane counts once.
  EXPECT_NEAR(ball_halfspaces(R, {{{0, 0, 1}, 0.3}, {{0, 0, 1}, 0.3}}), V - spherical_cap_volume(R, 0.3), tol);
  EXPECT_NEAR(ball_halfspaces(R, {{{0, 0, 1}, 0.3}, {{0, 0, 1}, 0.6}}), V - spherical_cap_volume(R, 0.3), tol);
  // Beyond two opposite planes through the centre: a disk, no volume.
  EXPECT_NEAR(ball_halfspaces(R, {{{0, 0, 1}, 0}, {{0, 0, -1}, 0}}), 0.0, tol);
  // Quarter of a slab: the planes x <= 0, y <= 0 and |z| <= h.
  EXPECT_NEAR(ball_halfspaces(R, {{{1, 0, 0}, 0}, {{0, 1, 0}, 0}, {{0, 0, 1}, 0.2}, {{0, 0, -1}, 0.2}}),
              0.25 * (V - 2 * spherical_cap_volume(R, 0.2)), tol);
  // The order of the planes does not matter.
  const std::vector<HalfSpace> a = {{unit({1, 0.2, 0}), 0.5}, {unit({0, 1, 0.3}), 0.6}, {unit({0.1, 0, 1}), 0.4}};
  const std::vector<HalfSpace> b = {a[2], a[0], a[1]};
  EXPECT_NEAR(ball_halfspaces(R, a), ball_halfspaces(R, b), tol);
}

TEST(VoidFractionGeometry, BallInPlanesMatchesMonteCarlo) {
  const double R = 1.5;
  struct Case {
    const char* name;
    std::vector<HalfSpace> planes;
  };
  const double s30 = 0.5, c30 = std::sqrt(3.0) / 2;
  std::vector<Case> cases = {
      {"box corner (0.5, 0.6, 0.4)", {{{-1, 0, 0}, 0.5}, {{0, -1, 0}, 0.6}, {{0, 0, -1}, 0.4}}},
      {"box corner at d/2 (0.5, 0.5, 0.5)", {{{-1, 0, 0}, 0.5}, {{0, -1, 0}, 0.5}, {{0, 0, -1}, 0.5}}},
      {"box edge (0.3, 0.3)", {{{-1, 0, 0}, 0.3}, {{0, -1, 0}, 0.3}}},
      {"narrow square channel |x|,|y| <= 0.6",
       {{{1, 0, 0}, 0.6}, {{-1, 0, 0}, 0.6}, {{0, 1, 0}, 0.6}, {{0, -1, 0}, 0.6}}},
      {"thin channel corner + floor", {{{1, 0, 0}, 0.4}, {{-1, 0, 0}, 0.5}, {{0, 1, 0}, 0.7}, {{0, 0, -1}, 0.2}}},
      {"hopper: 60 deg walls + floor", {{{-c30, 0, -s30}, 0.3}, {{c30, 0, -s30}, 0.4}, {{0, 0, -1}, 0.9}}},
      {"acute 20 deg wedge near the centre", {{{0, -1, 0}, 0.1}, {unit({-std::sin(0.35), std::cos(0.35), 0}), 0.2}}},
      {"obtuse 150 deg corner", {{{0, -1, 0}, 0.4}, {unit({-std::sin(2.6), std::cos(2.6), 0}), 0.3}}},
      {"centre outside: x >= 0.4, |y| <= 0.5", {{{-1, 0, 0}, -0.4}, {{0, 1, 0}, 0.5}, {{0, -1, 0}, 0.5}}},
      {"centre outside: solid box seen past its edge",
       {{{1, 0, 0}, 2.0}, {{-1, 0, 0}, -0.6}, {{0, 1, 0}, 2.0}, {{0, -1, 0}, -0.5}, {{0, 0, 1}, 0.8},
        {{0, 0, -1}, 0.8}}},
  };
  // Three circles through one point of the sphere (corners where the
  // boundary turns from one wall's circle to another's through a third):
  const double t = R / std::sqrt(3.0);
  cases.push_back({"three circles meet: x, y, z <= R/sqrt3", {{{1, 0, 0}, t}, {{0, 1, 0}, t}, {{0, 0, 1}, t}}});
  cases.push_back({"three circles meet: x, z >= 0, (1,1,sqrt2)/2 beyond R/2",
                   {{{-1, 0, 0}, 0}, {{0, 0, -1}, 0}, {{0.5, 0.5, std::sqrt(0.5)}, 0.5 * R}}});
  // A plane given twice, and once more further out.
  cases.push_back({"repeated planes", {{unit({1, 1, 0}), 0.5}, {unit({1, 1, 0}), 0.5}, {unit({-0.2, 0.6, 0.8}), 0.75},
                                       {unit({1, 1, 0}), 0.9}}});
  // Random sets of one to six planes at random angles and offsets, and as
  // many of axis and diagonal normals at round offsets (ties of all kinds).
  Rng gen(7);
  for (int c = 0; c < 24; ++c) {
    Case k{"random planes", {}};
    const int m = 1 + c % 6;
    for (int p = 0; p < m; ++p) k.planes.push_back({gen.unit(), gen.uniform(-0.6 * R, 1.1 * R)});
    cases.push_back(k);
  }
  const Vec3 dirs[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                       unit({1, 1, 0}), unit({-1, 1, 0}), unit({0, -1, 1}), {0.5, 0.5, std::sqrt(0.5)}};
  const double offsets[] = {-0.5, 0.0, 0.3, 0.5, 1.0 / std::sqrt(3.0), std::sqrt(0.5), 0.9};
  for (int c = 0; c < 24; ++c) {
    Case k{"axis/diagonal planes", {}};
    const int m = 2 + c % 5;
    for (int p = 0; p < m; ++p) k.planes.push_back({dirs[gen.next() % 10], R * offsets[gen.next() % 7]});
    cases.push_back(k);
  }
  std::uint64_t seed = 1000;
  int nonzero = 0;
  for (const Case& c : cases) {
    const double exact = ball_halfspaces(R, c.planes);
    nonzero += exact > 0.0;
    char what[96];
    std::snprintf(what, sizeof what, "%s (%zu planes)", c.name, c.planes.size());
    const bool named = std::strncmp(c.name, "random", 6) != 0 && std::strncmp(c.name, "axis", 4) != 0;
    expect_within_mc(exact, mc_ball_halfspaces(R, c.planes, named ? 2000000 : 1000000, seed++), 1e-12, what);
  }
  EXPECT_GE(nonzero, 45);  // the random sets are not all empty
}

// The sampling region of real walls: a plane, a solid box reaching into the
// sphere past one of its edges, and a rectangle under the sphere (not
// reaching its edge: exact like a plane).
TEST(VoidFractionGeometry, WallTruncationMatchesMonteCarlo) {
  const double R = 1.5;
  const Vec3 x{0.2, 0.1, 0.6};
  Wall floor = plane_wall({0, 0, 0}, {0, 0, 1});
  Wall obstacle;
  obstacle.kind = WallKind::box_obstacle;
  obstacle.lo = {1.0, -3.0, -1.0};
  obstacle.hi = {3.0, -0.5, 4.0};
  Wall sheet;
  sheet.kind = WallKind::bounded_plane;
  sheet.point = {0, 0, 1.7};
  sheet.normal = {0, 0, 1};
  sheet.axis_u = {1, 0, 0};
  sheet.axis_v = {0, 1, 0};
  sheet.half_u = sheet.half_v = 5.0;
  const std::vector<Wall> walls = {floor, obstacle, sheet};
  const SamplingRegion region = sampling_region(walls.data(), int(walls.size()), x, R);
  EXPECT_EQ(region.n_planes, 2);
  EXPECT_EQ(region.n_obstacles, 1);
  Rng rng(77);
  const long n = 4000000;
  long hits = 0;
  for (long s = 0; s < n; ++s) {
    const Vec3 y = rng.in_ball(x, R);
    const bool in_box = y.x > obstacle.lo.x && y.x < obstacle.hi.x && y.y > obstacle.lo.y && y.y < obstacle.hi.y &&
                        y.z > obstacle.lo.z && y.z < obstacle.hi.z;
    hits += y.z > 0.0 && y.z < 1.7 && !in_box;
  }
  expect_within_mc(sampling_fluid_volume(region, x, R), fraction_of(sphere_volume(R), hits, n), 1e-12,
                   "plane + solid box edge + rectangle");
}

// The tangent-plane approximation of a drum's mantle, measured: a particle
// of diameter 1 touching the inside of drums of radius 10 and 50.
TEST(VoidFractionGeometry, CylinderTangentPlaneErrorIsAsDocumented) {
  for (double rc : {10.0, 50.0}) {
    Wall drum;
    drum.kind = WallKind::cylinder;
    drum.point = {0, 0, 0};
    drum.normal = {0, 0, 1};
    drum.radius = rc;
    drum.inside = true;
    const double R = 1.5;
    const Vec3 x{rc - 0.5, 0, 0};
    const SamplingRegion region = sampling_region(&drum, 1, x, R);
    ASSERT_EQ(region.n_planes, 1);
    const double approx = sampling_fluid_volume(region, x, R);
    // Every point beyond the tangent plane is outside the drum, so the
    // approximation's error is exactly the sliver inside the sphere on the
    // centre's side of the plane but outside the drum: sampled directly.
    Rng rng(5);
    const long n = 4000000;
    long hits = 0;
    for (long s = 0; s < n; ++s) {
      const Vec3 y = rng.in_ball(x, R);
      hits += y.x <= rc && y.x * y.x + y.y * y.y >= rc * rc;
    }
    const Estimate sliver = fraction_of(sphere_volume(R), hits, n);
    const double rho2 = R * R - 0.25;  // radius² of the cut disk
    const double estimate = pi * rho2 * rho2 / (8 * rc);
    const double truth = approx - sliver.value;
    std::printf("  drum radius %.0f: tangent plane %.5f, true %.5f: +%.2f %% (+- %.2f %%; pi rho^4/8Rc: %.2f %%)\n", rc,
                approx, truth, 100 * sliver.value / truth, 100 * sliver.sigma / truth, 100 * estimate / truth);
    EXPECT_NEAR(sliver.value, estimate, 0.1 * estimate + 5 * sliver.sigma);
  }
}

// ---------------------------------------------------------------------------
// Bins

namespace {

// A host copy of the bins and a view onto it (host code must not read
// kernel memory directly).
struct HostBins {
  std::vector<int> start, end, index;
  std::vector<Vec3> pos;
  std::vector<double> radius;
  ParticleBinsView view;
  explicit HostBins(const ParticleBins& b)
      : start(b.bin_start.to_host()),
        end(b.bin_end.to_host()),
        index(b.index.to_host()),
        pos(b.sorted_pos.to_host()),
        radius(b.sorted_radius.to_host()),
        view(b.view()) {
    view.bin_start = start.data();
    view.bin_end = end.data();
    view.index = index.data();
    view.pos = pos.data();
    view.radius = radius.data();
  }
};

// Every particle image within `reach` of each query point is visited exactly
// once (brute force over images -2..2 periods away).
void check_bins(const std::vector<Vec3>& x, double bin, const PeriodicBox& box, double reach, int queries,
                std::uint64_t seed) {
  std::vector<double> r(x.size(), 0.1);
  DeviceArray<Vec3> pos(x);
  DeviceArray<double> rad(r);
  ParticleBins bins;
  bins.build(pos.data(), rad.data(), x.size(), bin, box);
  const HostBins h(bins);
  ASSERT_EQ(h.index.size(), x.size());
  std::vector<int> seen(x.size(), 0);
  for (int i : h.index) ++seen[std::size_t(i)];
  for (int s : seen) ASSERT_EQ(s, 1);  // a permutation
  const Vec3 L = box.hi - box.lo;
  Rng rng(seed);
  for (int q = 0; q < queries; ++q) {
    // Query points within a period (+- 1) of the box, so images -2..2 cover them.
    const Vec3 qlo{box.periodic[0] ? box.lo.x - 1 : -1, box.periodic[1] ? box.lo.y - 1 : -1,
                   box.periodic[2] ? box.lo.z - 1 : -1};
    const Vec3 qhi{box.periodic[0] ? box.hi.x + 1 : 11, box.periodic[1] ? box.hi.y + 1 : 11,
                   box.periodic[2] ? box.hi.z + 1 : 11};
    const Vec3 c{rng.uniform(qlo.x, qhi.x), rng.uniform(qlo.y, qhi.y), rng.uniform(qlo.z, qhi.z)};
    std::set<std::pair<int, std::int64_t>> visited;  // (particle, image code)
    bool duplicate = false;
    h.view.for_each_candidate(c, reach, [&](int slot, Vec3 y) {
      const int i = h.index[std::size_t(slot)];
      const Vec3 k = box.wrap(x[std::size_t(i)]);
      const std::int64_t code = (box.periodic[0] ? std::llround((y.x - k.x) / L.x) : 0) * 10000 +
                                (box.periodic[1] ? std::llround((y.y - k.y) / L.y) : 0) * 100 +
                                (box.periodic[2] ? std::llround((y.z - k.z) / L.z) : 0);
      if (norm(y - c) < reach) duplicate |= !visited.insert({i, code}).second;
    });
    EXPECT_FALSE(duplicate);
    std::size_t expected = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const Vec3 k = box.wrap(x[i]);
      for (int a = -2; a <= 2; ++a)
        for (int b = -2; b <= 2; ++b)
          for (int e = -2; e <= 2; ++e) {
            if ((a && !box.periodic[0]) || (b && !box.periodic[1]) || (e && !box.periodic[2])) continue;
            const Vec3 y = k + Vec3{a * L.x, b * L.y, e * L.z};
            if (norm(y - c) < reach) {
              ++expected;
              EXPECT_TRUE(visited.count({int(i), std::int64_t(a) * 10000 + b * 100 + e})) << "missed particle " << i;
            }
          }
    }
    EXPECT_EQ(visited.size(), expected);
  }
}

}  // namespace

TEST(VoidFractionBins, VisitEveryParticleWithinReach) {
  Rng rng(3);
  std::vector<Vec3> x(600);
  for (Vec3& p : x) p = {rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10)};
  PeriodicBox open;
  check_bins(x, 0.7, open, 1.6, 150, 11);  // several layers of bins
  check_bins(x, 2.5, open, 1.6, 150, 12);  // bins larger than the reach
  PeriodicBox periodic;
  periodic.lo = {0, 0, 0};
  periodic.hi = {10, 10, 10};
  periodic.periodic[0] = periodic.periodic[2] = true;
  check_bins(x, 0.9, periodic, 2.0, 150, 13);
  // A reach longer than half the period: images are seen more than once.
  PeriodicBox small = periodic;
  small.hi = {10, 10, 3.0};
  small.periodic[1] = true;
  std::vector<Vec3> y = x;
  for (Vec3& p : y) p.z = std::fmod(p.z, 3.0) + (p.x > 5 ? 3.0 : 0.0);  // some outside [lo, hi): wrapped on binning
  check_bins(y, 0.8, small, 2.2, 100, 14);
}

TEST(VoidFractionBins, AbsurdBinCountsGrowTheBins) {
  Rng rng(4);
  std::vector<Vec3> x(2000);
  for (Vec3& p : x) p = {rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10)};
  x[0] = {-1e5, 0, 0};
  x[1] = {1e5, 2e4, -3e4};
  std::vector<double> r(x.size(), 0.1);
  DeviceArray<Vec3> pos(x);
  DeviceArray<double> rad(r);
  ParticleBins bins;
  bins.build(pos.data(), rad.data(), x.size(), 0.2, {});
  EXPECT_TRUE(bins.bins_grown());
  EXPECT_LE(bins.bin_count(), std::size_t(1 << 20));
  std::printf("  bins grown from 0.2 to %.4g for a 2e5-wide scatter: %zu bins\n", bins.width().x, bins.bin_count());
  const HostBins h(bins);
  int found = 0;
  h.view.for_each_candidate({5, 5, 5}, 1.0, [&](int slot, Vec3 y) {
    const int i = h.index[std::size_t(slot)];
    found += norm(y - Vec3{5, 5, 5}) < 1.0 && i >= 2;
  });
  int expected = 0;
  for (std::size_t i = 2; i < x.size(); ++i) expected += norm(x[i] - Vec3{5, 5, 5}) < 1.0;
  EXPECT_EQ(found, expected);
  // Bins as asked when they fit.
  std::vector<Vec3> z(x.begin() + 2, x.end());
  DeviceArray<Vec3> pz(z);
  bins.build(pz.data(), rad.data(), z.size(), 0.2, {});
  EXPECT_FALSE(bins.bins_grown());
  EXPECT_DOUBLE_EQ(bins.width().x, 0.2);
}

// ---------------------------------------------------------------------------
// Void fraction

namespace {

// An independent Monte-Carlo estimate of ε_i = 1 - Σ_j V(sphere_j ∩ S_i)/V(S_i)
// for every particle, without walls: by brute force over all particles j;
// those wholly inside or outside S_i have no variance; for each one that
// straddles its surface, the fraction of sphere j inside S_i is sampled in
// stratified (jittered) fashion: the lens is symmetric about the line of
// centres, so uniform points in sphere j need only the distance t r_j from
// its centre (density 3 t²) and the cosine v of the angle to that line;
// K x K strata of (t, v), two points in each, which also give the variance.
struct McVoidFraction {
  std::vector<double> eps, sigma;
};
McVoidFraction mc_void_fractions(const HostParticles& h, double ratio, int K) {
  const std::size_t n = h.size();
  McVoidFraction out;
  out.eps.resize(n);
  out.sigma.resize(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t ii = 0; ii < std::int64_t(n); ++ii) {
    const std::size_t i = std::size_t(ii);
    const double R = ratio * h.radius[i];
    double solid = 0.0, var = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double rj = h.radius[j], D = norm(h.pos[j] - h.pos[i]);
      const double vj = sphere_volume(rj);
      if (D >= R + rj) continue;
      if (D + rj <= R) {
        solid += vj;
        continue;
      }
      Rng rng(0x5eed0000ull + i * 100003ull + j);
      double sum = 0.0, sq = 0.0;
      const double w = 1.0 / K;
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) {
          double f[2];
          for (int s = 0; s < 2; ++s) {
            const double t = (a + rng.uniform()) * w, v = -1.0 + 2.0 * (b + rng.uniform()) * w;
            const double rho = t * rj;
            f[s] = rho * rho + D * D - 2.0 * rho * D * v < R * R ? 3.0 * t * t : 0.0;
          }
          sum += f[0] + f[1];
          sq += (f[0] - f[1]) * (f[0] - f[1]);
        }
      const double strata = double(K) * K;
      solid += vj * sum / (2.0 * strata);
      var += vj * vj * sq / (4.0 * strata * strata);
    }
    const double vs = sphere_volume(R);
    out.eps[i] = 1.0 - solid / vs;
    out.sigma[i] = std::sqrt(var) / vs;
  }
  return out;
}

}  // namespace

TEST(VoidFraction, RandomPackingMatchesMonteCarlo) {
  // 250 non-overlapping spheres, diameters 0.8 to 1.2, solids fraction 0.32.
  const HostParticles h = random_packing(250, 0.0, 7.5, 0.4, 0.6, 21);
  const std::vector<double> eps = void_fractions(h, {}, {});
  ASSERT_EQ(eps.size(), h.size());
  // The same sum by brute force (same lens formula): the search is complete.
  double worst_brute = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double R = 3.0 * h.radius[i];
    double solid = 0.0;
    for (std::size_t j = 0; j < h.size(); ++j)
      solid += sphere_sphere_overlap_volume(R, h.radius[j], norm(h.pos[j] - h.pos[i]));
    worst_brute = std::max(worst_brute, std::fabs(eps[i] - (1.0 - solid / sphere_volume(R))));
  }
  EXPECT_LT(worst_brute, 1e-13);
  // An independent Monte-Carlo estimate of every particle's value.
  const McVoidFraction mc = mc_void_fractions(h, 3.0, 256);
  double worst = 0.0, worst_z = 0.0, worst_sigma = 0.0, eps_lo = 1.0, eps_hi = 0.0;
  int within_1e4 = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double diff = std::fabs(eps[i] - mc.eps[i]);
    worst = std::max(worst, diff);
    worst_sigma = std::max(worst_sigma, mc.sigma[i]);
    worst_z = std::max(worst_z, diff / mc.sigma[i]);
    within_1e4 += diff < 1e-4;
    eps_lo = std::min(eps_lo, eps[i]);
    eps_hi = std::max(eps_hi, eps[i]);
    EXPECT_LE(diff, 5.0 * mc.sigma[i]) << "particle " << i;
  }
  std::printf("  %zu particles, eps %.3f..%.3f: brute force agrees to %.1e; MC: largest |diff| %.2e, largest "
              "sigma %.2e, largest |diff|/sigma %.2f, %d of %zu within 1e-4\n",
              h.size(), eps_lo, eps_hi, worst_brute, worst, worst_sigma, worst_z, within_1e4, h.size());
}

// Simple-cubic lattice of spacing d in the bulk. A sampling sphere of 3d
// centred on a lattice particle gives 0.447096, 6.15 % below the lattice's
// 1 - π/6 = 0.476401: the sphere always holds its own particle and its six
// face neighbours whole, so it is denser than the lattice on average. That
// is a property of the particle-centred estimator (He et al. / Kuang et al.),
// not of the code; the brief's "within 3 % of 1 - π/6" cannot hold for it.
TEST(VoidFraction, SimpleCubicBulk) {
  const double d = 2e-3;
  const int n = 9;
  const HostParticles h = lattice(n, n, n, d);
  const std::vector<double> eps = void_fractions(h, {}, {});
  const double bulk = simple_cubic_bulk(d), lattice_value = 1.0 - pi / 6.0;
  EXPECT_NEAR(bulk, 0.44709621462744376, 1e-14);
  int interior = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Vec3 x = (1.0 / d) * h.pos[i];
    if (std::min({x.x, x.y, x.z}) < 2.0 || std::max({x.x, x.y, x.z}) > n - 2.0) continue;
    EXPECT_NEAR(eps[i], bulk, 1e-12);
    ++interior;
  }
  EXPECT_EQ(interior, 125);
  std::printf("  simple cubic, sampling diameter 3d: eps = %.6f; 1 - pi/6 = %.6f (%+.2f %%)\n", bulk, lattice_value,
              100 * (bulk / lattice_value - 1));
  EXPECT_NEAR(bulk / lattice_value - 1.0, -0.0615, 5e-4);
  // A larger sampling sphere (diameter 6d) approaches the lattice value.
  VoidFractionSettings wide;
  wide.sampling_ratio = 6.0;
  const std::vector<double> eps6 = void_fractions(lattice(13, 13, 13, d), {}, {}, wide);
  const double centre6 = eps6[(6 * 13 + 6) * 13 + 6];
  std::printf("  sampling diameter 6d: eps = %.6f (%+.2f %%)\n", centre6, 100 * (centre6 / lattice_value - 1));
  EXPECT_NEAR(centre6, 0.4841602869678804, 1e-12);  // the same Python sum
}

// Lattice starting d/2 above a plane wall: the truncated sampling sphere of a
// particle touching the wall sees the bulk value within 3 %; without the
// truncation it counts the wall's side as fluid.
TEST(VoidFraction, SimpleCubicAtPlaneWall) {
  const double d = 1.0;
  const int n = 9;
  const HostParticles h = lattice(n, n, 6, d);
  const std::vector<Wall> walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  const std::vector<double> cut = void_fractions(h, walls, {});
  VoidFractionSettings whole;
  whole.truncate_at_walls = false;
  const std::vector<double> raw = void_fractions(h, walls, {}, whole);
  const double bulk = simple_cubic_bulk(d);
  const std::size_t first = 4 * n + 4, second = first + std::size_t(n * n);  // lateral centre, layers 1 and 2
  std::printf("  plane wall: bulk %.6f; layer 1 truncated %.6f (%+.2f %%), untruncated %.6f (%+.2f %%); layer 2 %.6f\n",
              bulk, cut[first], 100 * (cut[first] / bulk - 1), raw[first], 100 * (raw[first] / bulk - 1), cut[second]);
  EXPECT_LT(std::fabs(cut[first] / bulk - 1.0), 0.03);
  EXPECT_GT(std::fabs(raw[first] / bulk - 1.0), 0.03);
  // Exactly: 6 spheres whole, 8 lenses at d√2, 4 at d√3, in the sphere less a cap of h = d/2.
  const double R = 1.5, r = 0.5;
  const double solid = 6 * sphere_volume(r) + 8 * sphere_sphere_overlap_volume(R, r, std::sqrt(2.0)) +
                       4 * sphere_sphere_overlap_volume(R, r, std::sqrt(3.0));
  EXPECT_NEAR(cut[first], 1.0 - solid / (sphere_volume(R) - spherical_cap_volume(R, 0.5)), 1e-12);
  EXPECT_NEAR(raw[first], 1.0 - solid / sphere_volume(R), 1e-12);
  // The second layer's sampling sphere just touches the wall: the bulk value.
  EXPECT_NEAR(cut[second], bulk, 1e-12);
}

// A box container: six planes; the corner particle's sampling sphere is cut by
// three walls whose regions overlap at the edges and the corner.
TEST(VoidFraction, SimpleCubicInBoxCorner) {
  const double d = 1.0;
  const int n = 8;
  const HostParticles h = lattice(n, n, n, d);
  const std::vector<Wall> walls = box_container({0, 0, 0}, {n * d, n * d, n * d});
  const std::vector<double> cut = void_fractions(h, walls, {});
  VoidFractionSettings whole;
  whole.truncate_at_walls = false;
  const std::vector<double> raw = void_fractions(h, walls, {}, whole);
  const double bulk = simple_cubic_bulk(d);
  auto at = [&](int i, int j, int k) { return std::size_t((k * n + j) * n + i); };
  struct Spot {
    const char* name;
    std::size_t i;
  };
  const Spot spots[] = {{"face", at(4, 4, 0)}, {"edge", at(0, 4, 0)}, {"corner", at(0, 0, 0)},
                        {"far corner", at(n - 1, n - 1, n - 1)}};
  for (const Spot& s : spots) {
    std::printf("  box %-10s truncated %.6f (%+.2f %% of bulk), untruncated %.6f (%+.2f %%)\n", s.name, cut[s.i],
                100 * (cut[s.i] / bulk - 1), raw[s.i], 100 * (raw[s.i] / bulk - 1));
    EXPECT_LT(std::fabs(cut[s.i] / bulk - 1.0), 0.03) << s.name;
    EXPECT_GT(std::fabs(raw[s.i] / bulk - 1.0), 0.03) << s.name;
  }
  // The corner by hand: 4 spheres whole (itself, 3 face neighbours), 3 lenses
  // at d√2 and 1 at d√3, in the sphere inside three planes at d/2 (the
  // ball-in-planes volume is checked against Monte Carlo above).
  const double R = 1.5, r = 0.5;
  const double solid = 4 * sphere_volume(r) + 3 * sphere_sphere_overlap_volume(R, r, std::sqrt(2.0)) +
                       sphere_sphere_overlap_volume(R, r, std::sqrt(3.0));
  const std::vector<HalfSpace> corner = {{{-1, 0, 0}, 0.5}, {{0, -1, 0}, 0.5}, {{0, 0, -1}, 0.5}};
  EXPECT_NEAR(cut[at(0, 0, 0)], 1.0 - solid / ball_halfspaces(R, corner), 1e-12);
  EXPECT_NEAR(cut[at(n - 1, n - 1, n - 1)], cut[at(0, 0, 0)], 1e-12);
  // Without the edge and corner terms (caps only) the corner would read:
  const double caps_only = sphere_volume(R) - 3 * spherical_cap_volume(R, 0.5);
  std::printf("  corner with caps subtracted independently (no edge/corner terms): %.6f\n", 1 - solid / caps_only);
}

// A periodic box of 3 x 3 x 3 lattice spacings, smaller than the sampling
// sphere's reach: every particle sees the infinite lattice, its neighbours'
// images counted once each, some particles through several images.
TEST(VoidFraction, PeriodicImagesSmallerThanTheSphere) {
  const double d = 1.0;
  const HostParticles h = lattice(3, 3, 3, d, {-0.2, 0.1, 0.3});
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {3, 3, 3};
  box.periodic[0] = box.periodic[1] = box.periodic[2] = true;
  const std::vector<double> eps = void_fractions(h, {}, box);
  for (double e : eps) EXPECT_NEAR(e, simple_cubic_bulk(d), 1e-12);
  // Periodic in x and y only, between planes z = 0.3 and z = 3.3: each
  // particle is a wall particle of the plane-wall lattice.
  box.periodic[2] = false;
  const std::vector<Wall> walls = {plane_wall({0, 0, 0.3}, {0, 0, 1}), plane_wall({0, 0, 3.3}, {0, 0, -1})};
  const std::vector<double> slab = void_fractions(h, walls, box);
  const double R = 1.5, r = 0.5;
  const double solid = 6 * sphere_volume(r) + 8 * sphere_sphere_overlap_volume(R, r, std::sqrt(2.0)) +
                       4 * sphere_sphere_overlap_volume(R, r, std::sqrt(3.0));
  const double wall_value = 1.0 - solid / (sphere_volume(R) - spherical_cap_volume(R, 0.5));
  for (std::size_t i = 0; i < h.size(); ++i) {
    const int layer = int(std::lround(h.pos[i].z - 0.8));
    EXPECT_NEAR(slab[i], layer == 1 ? simple_cubic_bulk(d) : wall_value, 1e-12) << i;
  }
}

// Same numbers on 1 and 2 OpenMP threads, to the last bit, with every kind
// of wall in play.
TEST(VoidFraction, ThreadCountDoesNotChangeResults) {
  const HostParticles h = random_packing(1500, 0.0, 14.0, 0.3, 0.6, 5);
  std::vector<Wall> walls = box_container({0, 0, 0}, {14, 14, 14});
  Wall obstacle;
  obstacle.kind = WallKind::box_obstacle;
  obstacle.lo = {5, 5, -1};
  obstacle.hi = {6, 9, 3};
  Wall drum;
  drum.kind = WallKind::cylinder;
  drum.point = {7, 7, 7};
  drum.normal = {0, 0, 1};
  drum.radius = 9.0;
  drum.inside = true;
  walls.push_back(obstacle);
  walls.push_back(drum);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<double> one = void_fractions(h, walls, {});
  omp_set_num_threads(2);
  const std::vector<double> two = void_fractions(h, walls, {});
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), two.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

// End to end in a box container: particles nearest the corners against a
// plain Monte-Carlo estimate (points in the sampling sphere and the box; the
// fraction inside any sphere).
TEST(VoidFraction, BoxCornerParticlesMatchMonteCarlo) {
  const double L = 7.0;
  const HostParticles h = random_packing(200, 0.0, L, 0.4, 0.6, 33);
  const std::vector<Wall> walls = box_container({0, 0, 0}, {L, L, L});
  const std::vector<double> eps = void_fractions(h, walls, {});
  std::vector<std::pair<double, std::size_t>> by_corner;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Vec3 x = h.pos[i];
    const double dx = std::min(x.x, L - x.x), dy = std::min(x.y, L - x.y), dz = std::min(x.z, L - x.z);
    by_corner.push_back({dx + dy + dz, i});
  }
  std::sort(by_corner.begin(), by_corner.end());
  for (int c = 0; c < 6; ++c) {
    const std::size_t i = by_corner[std::size_t(c)].second;
    const double R = 3.0 * h.radius[i];
    std::vector<std::size_t> near;
    for (std::size_t j = 0; j < h.size(); ++j)
      if (norm(h.pos[j] - h.pos[i]) < R + h.radius[j]) near.push_back(j);
    Rng rng(900 + std::uint64_t(c));
    const long n = 2000000;
    long fluid = 0, solid = 0;
    for (long s = 0; s < n; ++s) {
      const Vec3 y = rng.in_ball(h.pos[i], R);
      if (y.x <= 0 || y.y <= 0 || y.z <= 0 || y.x >= L || y.y >= L || y.z >= L) continue;
      ++fluid;
      for (std::size_t j : near)
        if (norm2(y - h.pos[j]) < h.radius[j] * h.radius[j]) {
          ++solid;
          break;
        }
    }
    const double phi = double(solid) / double(fluid);
    char what[96];
    std::snprintf(what, sizeof what, "particle %zu, %.2f from the corner walls", i, by_corner[std::size_t(c)].first);
    expect_within_mc(eps[i], {1.0 - phi, std::sqrt(phi * (1 - phi) / double(fluid))}, 0.0, what);
  }
}
