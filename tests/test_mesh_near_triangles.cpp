// Each particle's list of nearby triangles for static meshes
// (MeshNearTriangles, used by the mesh-contact kernel in place of the mesh
// grid's lookup): every triangle within radius + skin, in ascending order,
// against brute force over all triangles; the lists appended for newcomers
// and carried through a compaction against a fresh listing; and a conical
// hopper's discharge (a feed appending spheres, an outlet compacting them,
// a restart) that runs the same, bit for bit, with the lists and with the
// grid's lookup at every step.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/mesh_near_triangles.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/triangle_geometry.hpp"
#include "dem_test_support.hpp"
#include "formats/case_file.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

DemCase conical_hopper() {
  return read_dem_case(std::string(WINNOW_SOURCE_DIR) + "/cases/conical_hopper/case.toml");
}

// Two meshes that overlap: the hopper (192 triangles) and a copy 7 mm
// aside, so that a particle's list runs over both, mesh by mesh.
std::vector<TriangleMesh> two_hoppers() {
  std::vector<TriangleMesh> meshes = conical_hopper().settings.meshes;
  TriangleMesh copy = meshes.at(0);
  copy.name = "shifted";
  for (Vec3& v : copy.vertices) v += Vec3{7e-3, 0, 0};
  meshes.push_back(copy);
  return meshes;
}

// Random spheres of radius 1.5-2 mm over the meshes' bounding box.
HostParticles spheres_over(const MeshWalls& walls, std::size_t n, unsigned seed) {
  Vec3 lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  for (int m = 0; m < int(walls.names().size()); ++m)
    for (const Vec3& v : walls.world_vertices(m)) {
      lo = {std::fmin(lo.x, v.x), std::fmin(lo.y, v.y), std::fmin(lo.z, v.z)};
      hi = {std::fmax(hi.x, v.x), std::fmax(hi.y, v.y), std::fmax(hi.z, v.z)};
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  HostParticles p;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x{lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng)};
    p.add(x, {}, 1.5e-3 + 0.5e-3 * u(rng), 2500.0, 0, std::int64_t(i));
  }
  return p;
}

// Brute force: every triangle (global index, ascending) of every mesh within r of x.
std::vector<int> triangles_within(const MeshWalls& walls, Vec3 x, double r) {
  std::vector<int> out;
  int first = 0;
  for (int m = 0; m < int(walls.names().size()); ++m) {
    const std::vector<Vec3> v = walls.world_vertices(m);
    for (std::size_t t = 0; t < v.size() / 3; ++t)
      if (norm2(x - closest_point_on_triangle(x, v[3 * t], v[3 * t + 1], v[3 * t + 2]).point) < r * r)
        out.push_back(first + int(t));
    first += int(v.size() / 3);
  }
  return out;
}

std::vector<int> list_of(const MeshNearTriangles& near, std::size_t i) {
  const std::vector<int> start = near.start_host(), tri = near.triangles_host();
  return std::vector<int>(tri.begin() + start.at(i), tri.begin() + start.at(i + 1));
}

}  // namespace

// 3,000 random spheres, skin 1 mm: each one's list is exactly the triangles
// within its radius plus the skin, ascending (so mesh by mesh).
TEST(MeshNearTriangles, ListsEveryTriangleWithinReachInAscendingOrder) {
  const double skin = 1e-3;
  const MeshWalls walls(two_hoppers(), 2e-3 + skin);
  ASSERT_EQ(walls.dropped_triangles(), 0u);
  const HostParticles h = spheres_over(walls, 3000, 7);
  Particles p;
  p.upload(h);
  MeshNearTriangles near;
  near.list(p, 0, walls.view(), skin);
  ASSERT_TRUE(near.listed());
  ASSERT_EQ(near.particles(), h.size());
  const std::vector<int> start = near.start_host(), tri = near.triangles_host();
  std::size_t both = 0, total = 0;
  const int first_of_copy = int(walls.triangle_count(0));
  for (std::size_t i = 0; i < h.size(); ++i) {
    const std::vector<int> listed(tri.begin() + start[i], tri.begin() + start[i + 1]);
    const std::vector<int> expected = triangles_within(walls, h.pos[i], h.radius[i] + skin);
    EXPECT_EQ(listed, expected) << "particle " << i;
    total += expected.size();
    both += !expected.empty() && expected.front() < first_of_copy && expected.back() >= first_of_copy;
  }
  EXPECT_EQ(near.entries(), total);
  // The test means something: many spheres have triangles of both meshes
  // (measured 4,801 entries in all).
  EXPECT_GT(both, 100u);
  EXPECT_GT(total, 3000u);
}

// Lists appended behind the others (a feed) and carried through a
// compaction (an outlet) are those a fresh listing of the same spheres gives.
TEST(MeshNearTriangles, AppendedAndCompactedListsAreThoseOfAFreshListing) {
  const double skin = 1e-3;
  const MeshWalls walls(two_hoppers(), 2e-3 + skin);
  const HostParticles all = spheres_over(walls, 2000, 11);
  HostParticles first_part;
  for (std::size_t i = 0; i < 1500; ++i) first_part.add(all.pos[i], {}, all.radius[i], 2500.0, 0, all.id[i]);
  Particles p;
  p.upload(first_part);
  MeshNearTriangles appended;
  EXPECT_THROW(appended.list(p, 1000, walls.view(), skin), std::logic_error);  // nothing listed to append to
  appended.list(p, 0, walls.view(), skin);
  p.upload(all);
  appended.list(p, 1500, walls.view(), skin);
  MeshNearTriangles fresh;
  fresh.list(p, 0, walls.view(), skin);
  EXPECT_EQ(appended.start_host(), fresh.start_host());
  EXPECT_EQ(appended.triangles_host(), fresh.triangles_host());

  // Keep all but every third, in reverse order; the dropped ones go behind.
  std::vector<int> order;
  for (int i = int(all.size()) - 1; i >= 0; --i)
    if (i % 3 != 0) order.push_back(i);
  const std::size_t n_keep = order.size();
  for (int i = 0; i < int(all.size()); i += 3) order.push_back(i);
  DeviceArray<int> order_device(order);
  MeshNearTriangles kept = fresh;
  kept.permute(order_device, n_keep);
  ASSERT_EQ(kept.particles(), n_keep);
  std::size_t entries = 0;
  for (std::size_t k = 0; k < n_keep; ++k) {
    const std::vector<int> expected = list_of(fresh, std::size_t(order[k]));
    EXPECT_EQ(list_of(kept, k), expected) << "kept particle " << k;
    entries += expected.size();
  }
  EXPECT_EQ(kept.entries(), entries);
  kept.clear();
  EXPECT_FALSE(kept.listed());
}

// The conical hopper with a feed poured in on top of its fill (spheres
// appended a few at a time) and its outlet (compactions), 0.3 s: the run
// with the lists is the run with the grid's lookup at every step, positions,
// velocities, spins and forces to the bit, and so is one restarted from its
// state at 0.15 s (a restore drops the lists until the next build) in a
// copy of the system restored into.
TEST(MeshNearTriangles, HopperDischargeIsBitIdenticalWithAndWithoutLists) {
  const DemCase c = conical_hopper();
  DemSettings with = c.settings;
  InsertionSpec feed = with.insertions.at(0);
  feed.count = 0;
  feed.rate = 1500.0;  // one every 0.67 ms: appended, not built
  feed.lo = {-0.015, -0.015, 0.095};
  feed.hi = {0.015, 0.015, 0.11};
  feed.velocity = {0, 0, -0.5};
  feed.start = 0.02;
  feed.seed = 9;
  with.insertions.push_back(feed);
  DemSettings without = with;
  without.mesh_triangle_lists = false;
  DemSystem a(c.particles, c.walls, c.materials, c.overrides, with);
  DemSystem b(c.particles, c.walls, c.materials, c.overrides, without);
  const long half = long(0.15 / with.time_step);
  a.run(half);
  b.run(half);
  EXPECT_TRUE(same_particle_bits(a.particles_by_id(), b.particles_by_id())) << "at 0.15 s";
  const DemState mid = a.save();
  a.run(half);
  b.run(half);
  // The restarted run is a copy of the system it was restored into, which
  // is gone before it runs: the copy lists against its own meshes.
  std::optional<DemSystem> r;
  {
    DemSystem restored(c.particles, c.walls, c.materials, c.overrides, with);
    restored.restore(mid);
    r.emplace(restored);
  }
  r->run(half);
  const HostParticles pa = a.particles_by_id(), pb = b.particles_by_id(), pr = r->particles_by_id();
  EXPECT_TRUE(same_particle_bits(pa, pb)) << "at 0.3 s";
  EXPECT_TRUE(same_particle_bits(pa, pr)) << "restarted at 0.15 s";
  // What makes the comparison mean something: the lists were used, spheres
  // were appended and removed, and many touch the mesh.
  EXPECT_TRUE(a.wall_contacts().near_triangles().listed());
  EXPECT_FALSE(b.wall_contacts().near_triangles().listed());
  EXPECT_GT(a.neighbors().append_count(), 50);
  EXPECT_GT(a.neighbors().compaction_count(), 5);
  ASSERT_EQ(a.outlet_totals().count.size(), 1u);
  EXPECT_GT(a.outlet_totals().count[0], 50);
  std::size_t touching = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) touching += a.meshes().touches(pa.pos[i], pa.radius[i]) ? 1 : 0;
  EXPECT_GT(touching, 100u);
  EXPECT_GE(a.wall_contacts().near_triangles().entries(), touching);  // each has a triangle listed
}
