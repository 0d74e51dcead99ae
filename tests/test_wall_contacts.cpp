// Wall-contact slots (dem/wall_contacts.hpp): only particles within their
// radius plus the skin of a wall hold springs for the walls; the others
// skip the wall tests until the next rebuild. Checked here: which particles
// hold a slot after a rebuild (the geometry, recomputed on the host), that
// the run is the same bit for bit as one where every particle keeps a slot
// (moving walls keep them all), and that a checkpoint state of before slots
// (a slot per particle, springs stored wall by wall) continues bit for bit.
#include <gtest/gtest.h>

#include <utility>

#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

// dem_test_support.hpp's lattice in a box, 8 x 8 x 8 spheres: wall
// contacts with springs, and most spheres far from every wall. `moving`:
// the planes given a rigid motion of zero speed about an axis through
// their point (so every particle keeps a slot).
Scene box_of_spheres(bool moving = false) {
  Scene s = lattice_in_a_box(8, 11, 0.2);
  if (moving)
    for (Wall& w : s.walls) {
      w.motion.omega = {0, 0, 1e-150};  // moves() is true; the pose changes by 1e-153, below any digit that counts
      w.motion.pivot = w.point;
    }
  return s;
}

// The state after `steps` and a neighbour-list rebuild.
DemState rebuilt_after(DemSystem& sys, long steps) {
  sys.run(steps);
  sys.rebuild_neighbor_list();
  return sys.save();
}

}  // namespace

// After a rebuild a particle holds a slot exactly when it lies within its
// radius plus the skin of a wall (after 200 steps of the fall: 231 of the
// 512, those on the floor and along the side walls).
TEST(WallContacts, SlotsAreHeldByParticlesNearAWallOnly) {
  const Scene s = box_of_spheres();
  DemSystem sys = s.make();
  const DemState st = rebuilt_after(sys, 200);
  const HostParticles& p = st.particles;
  ASSERT_EQ(st.walls.slot.size(), p.size());
  std::size_t near = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    bool within = false;
    for (const Wall& w : s.walls) {
      const double d = std::fabs(dot(p.pos[i] - w.point, w.normal));
      within = within || d < p.radius[i] + s.settings.skin;
    }
    near += within;
    EXPECT_EQ(st.walls.slot[i] >= 0, within) << "particle " << p.id[i] << " at " << p.pos[i].x << " "
                                              << p.pos[i].y << " " << p.pos[i].z;
  }
  std::printf("  %zu of %zu particles hold a slot\n", st.walls.active.size(), p.size());
  EXPECT_EQ(st.walls.active.size(), near);
  EXPECT_EQ(st.walls.shear.size(), near * s.walls.size());
  EXPECT_LT(near, p.size());
  EXPECT_GT(near, 0u);
}

// The same run with every particle holding a slot (walls that "move" by
// nothing): the same bits after 1000 steps and several rebuilds, so the
// particles without a slot missed no wall contact.
TEST(WallContacts, RunIsTheRunWithASlotForEveryParticle) {
  DemSystem sparse = box_of_spheres(false).make();
  DemSystem dense = box_of_spheres(true).make();
  sparse.run(1000);
  dense.run(1000);
  const DemState a = sparse.save(), b = dense.save();
  std::printf("  slots: %zu (static walls) vs %zu (moving walls) of %zu; %ld list builds\n", a.walls.active.size(),
              b.walls.active.size(), a.particles.size(), sparse.neighbors().rebuild_count());
  EXPECT_EQ(b.walls.active.size(), b.particles.size());
  EXPECT_LT(a.walls.active.size(), a.particles.size());
  EXPECT_GT(sparse.neighbors().rebuild_count(), 3);
  EXPECT_TRUE(same_particle_bits(sparse.particles_by_id(), dense.particles_by_id()));
}

// A state saved before slots existed: every particle its own slot and the
// springs stored wall by wall ([wall * n + particle]). Restored, it
// continues bit for bit as the state it was converted from.
TEST(WallContacts, StateOfBeforeSlotsContinuesBitForBit) {
  const Scene s = box_of_spheres();
  DemSystem sys = s.make();
  sys.run(300);
  DemState now = sys.save();
  const std::size_t n = now.particles.size(), nw = s.walls.size();
  DemState old = now;
  old.walls.slot.clear();
  old.walls.shear.assign(nw * n, Vec3{});
  old.walls.rolling.assign(now.walls.rolling.empty() ? 0 : nw * n, Vec3{});
  old.walls.active.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = now.walls.slot[i];
    if (k < 0) continue;
    old.walls.active[i] = now.walls.active[std::size_t(k)];
    for (std::size_t w = 0; w < nw; ++w) {
      old.walls.shear[w * n + i] = now.walls.shear[std::size_t(k) * nw + w];
      if (!old.walls.rolling.empty()) old.walls.rolling[w * n + i] = now.walls.rolling[std::size_t(k) * nw + w];
    }
  }
  DemSystem from_old = s.make();
  from_old.restore(old);
  sys.run(300);
  from_old.run(300);
  EXPECT_TRUE(same_particle_bits(sys.particles_by_id(), from_old.particles_by_id()));
}

// The rolling springs at walls are held only for the elastic-plastic rolling
// model (the only one that reads them: 144 bytes a slot with six walls). A
// constant-torque run holds none and restarts bit for bit; a state with
// some restored into it drops them, and the run is the same.
TEST(WallContacts, RollingSpringsAreHeldOnlyForTheElasticPlasticModel) {
  auto nonzero = [](const std::vector<Vec3>& v) {
    std::size_t c = 0;
    for (const Vec3& x : v) c += norm(x) > 0.0;
    return c;
  };
  DemSystem epsd = box_of_spheres().make();
  const DemState with = rebuilt_after(epsd, 200);
  EXPECT_EQ(with.walls.rolling.size(), with.walls.shear.size());
  EXPECT_GT(nonzero(with.walls.rolling), 0u);

  Scene cdt = box_of_spheres();
  cdt.settings.contact.rolling = RollingModel::constant_torque;
  DemSystem straight = cdt.make(), first = cdt.make();
  straight.run(500);
  first.run(200);
  const DemState saved = first.save();
  EXPECT_TRUE(saved.walls.rolling.empty());
  EXPECT_GT(nonzero(saved.walls.shear), 0u);
  DemState given = saved;
  given.walls.rolling.assign(saved.walls.shear.size(), Vec3{1e-9, 0, 0});
  for (const DemState* s : {&saved, &std::as_const(given)}) {
    DemSystem resumed = cdt.make();
    resumed.restore(*s);
    resumed.run(300);
    EXPECT_TRUE(same_particle_bits(straight.particles_by_id(), resumed.particles_by_id()))
        << (s == &saved ? "restarted" : "restarted with rolling springs given");
  }
}

// Slots out of order, shared, or beyond the pool are refused.
TEST(WallContacts, InconsistentSlotsAreRefused) {
  const Scene s = box_of_spheres();
  DemSystem sys = s.make();
  const DemState good = rebuilt_after(sys, 50);
  std::size_t first = 0, second = 0;
  for (std::size_t i = 0, found = 0; i < good.walls.slot.size() && found < 2; ++i)
    if (good.walls.slot[i] >= 0) (found++ == 0 ? first : second) = i;
  auto refused = [&](DemState bad) {
    DemSystem other = s.make();
    try {
      other.restore(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  DemState shared = good;
  shared.walls.slot[second] = shared.walls.slot[first];
  EXPECT_NE(refused(shared).find("out of order"), std::string::npos);
  DemState beyond = good;
  beyond.walls.slot[second] = int(good.walls.active.size());
  EXPECT_NE(refused(beyond).find("beyond"), std::string::npos);
  DemState short_springs = good;
  short_springs.walls.shear.pop_back();
  EXPECT_NE(refused(short_springs).find("springs do not match"), std::string::npos);
}

// The invariant the slots rest on, step by step: a particle without a slot
// overlaps no wall (it was farther than its radius plus the skin at the
// last rebuild and has moved less than half the skin since).
TEST(WallContacts, NoParticleWithoutASlotTouchesAWall) {
  const Scene s = box_of_spheres();
  DemSystem sys = s.make();
  long checked = 0;
  for (int step = 0; step < 1000; ++step) {
    sys.step();
    if (step % 10) continue;
    const DemState st = sys.save();
    for (std::size_t i = 0; i < st.particles.size(); ++i) {
      if (st.walls.slot[i] >= 0) continue;
      ++checked;
      for (const Wall& w : s.walls)
        ASSERT_GT(std::fabs(dot(st.particles.pos[i] - w.point, w.normal)), st.particles.radius[i]) << step;
    }
  }
  EXPECT_GT(checked, 10000);
}
