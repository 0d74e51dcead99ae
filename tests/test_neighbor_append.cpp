// Appending inserted spheres to the neighbour list without a build
// (NeighborList::append_particles): the list after an append against brute
// force at the build positions, the springs it keeps, when it builds
// instead, and a feed onto a pile whose every touching pair is listed at
// every step and whose forces match a freshly built list's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <set>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

using PairSet = std::set<std::pair<std::int64_t, std::int64_t>>;

std::pair<std::int64_t, std::int64_t> ids_of(const HostParticles& p, std::size_t i, std::size_t j) {
  return {std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])};
}

// The listed pairs by ids. Counts what breaks the CSR structure: a partner
// not after its row, a pair listed twice, a reverse view that does not hold
// every pair once, grouped by partner in pair order.
PairSet listed_pairs(const NeighborList& list, const HostParticles& p, std::size_t& broken) {
  const std::vector<int> rows = list.row_start.to_host(), part = list.partner.to_host();
  const std::vector<int> rs = list.reverse_start.to_host(), rp = list.reverse_pair.to_host();
  const std::size_t n = p.size(), m = part.size();
  PairSet out;
  broken = rows.size() == n + 1 && rs.size() == n + 1 && rp.size() == m && rows[n] == int(m) ? 0 : 1;
  if (broken) return out;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const int j = part[std::size_t(k)];
      if (j <= int(i) || std::size_t(j) >= n || !out.insert(ids_of(p, i, std::size_t(j))).second) ++broken;
    }
  std::vector<int> seen(m, 0);
  for (std::size_t j = 0; j < n; ++j)
    for (int q = rs[j]; q < rs[j + 1]; ++q) {
      const int k = rp[std::size_t(q)];
      if (k < 0 || std::size_t(k) >= m || part[std::size_t(k)] != int(j) || seen[std::size_t(k)]++ ||
          (q > rs[j] && k <= rp[std::size_t(q) - 1]))
        ++broken;
    }
  for (int s : seen) broken += s != 1;
  return out;
}

// Every pair within r_i + r_j + skin at the given positions (nearest image).
PairSet pairs_within(const HostParticles& p, const std::vector<Vec3>& x, double skin, const PeriodicBox& box) {
  PairSet out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (norm2(box.minimum_image(x[i] - x[j])) < cut * cut) out.insert(ids_of(p, i, j));
    }
  return out;
}

// n spheres of radius r at random in [0, side)^3 (overlaps allowed: only
// the list is tested), ids from first_id.
HostParticles random_spheres(int n, double side, double r, std::int64_t first_id, const PeriodicBox& box,
                             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  HostParticles p;
  for (int i = 0; i < n; ++i)
    p.add(box.wrap({side * u(rng), side * u(rng), side * u(rng)}), {}, r, 2700.0, 0, first_id + i);
  return p;
}

struct AppendCheck {
  std::size_t broken = 0, missing = 0, extra = 0, pairs = 0, new_pairs = 0, moved_pairs = 0;
  std::size_t springs_lost = 0, new_pairs_with_history = 0;
  long builds = 0, appends = 0;
};

// 3000 spheres listed, then moved by up to 0.45 skin (a list that does not
// need a build yet), then `added` newcomers of radius r_new appended. The
// list must hold exactly the pairs within the cutoff at the build
// positions: the old spheres' at the build, the newcomers' where they are.
AppendCheck append_to_a_cloud(int periodic_axes, int added, double r_new) {
  const double side = 0.03, r = 1e-3, skin = 0.2e-3;
  PeriodicBox box;
  box.lo = {0, 0, 0};
  box.hi = {side, side, side};
  for (int d = 0; d < periodic_axes; ++d) box.periodic[d] = true;
  std::mt19937_64 rng(5 + unsigned(periodic_axes));
  Particles p;
  p.upload(random_spheres(3000, side, r, 0, box, rng));
  WallContacts walls;
  walls.reset(p.size(), 0);
  NeighborList list(skin, box);
  list.rebuild(p, walls);
  const HostParticles built = p.download();  // list order
  // Distinct springs and every other pair touching, to follow by ids.
  std::vector<Vec3> shear(list.pair_count());
  std::vector<std::uint8_t> touching(list.pair_count());
  for (std::size_t k = 0; k < shear.size(); ++k) {
    shear[k] = {double(k) + 1.0, 0.5, -double(k)};
    touching[k] = std::uint8_t(k % 2);
  }
  list.shear.assign(shear);
  list.touching.assign(touching);
  std::map<std::pair<std::int64_t, std::int64_t>, std::pair<Vec3, std::uint8_t>> history;
  {
    const std::vector<int> rows = list.row_start.to_host(), part = list.partner.to_host();
    for (std::size_t i = 0; i < built.size(); ++i)
      for (int k = rows[i]; k < rows[i + 1]; ++k) {
        const std::size_t j = std::size_t(part[std::size_t(k)]);
        const Vec3 s = built.id[i] < built.id[j] ? shear[std::size_t(k)] : -shear[std::size_t(k)];
        history[ids_of(built, i, j)] = {s, touching[std::size_t(k)]};
      }
  }
  HostParticles moved = built;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (Vec3& x : moved.pos) x = box.wrap(x + 0.45 * skin / std::sqrt(3.0) * Vec3{u(rng), u(rng), u(rng)});
  p.upload(moved);
  const HostParticles newcomers = random_spheres(added, side, r_new, 100000, box, rng);
  p.append(newcomers);
  walls.grow(p.size());
  list.append_particles(p, walls, built.size());

  AppendCheck c;
  c.builds = list.rebuild_count();
  c.appends = list.append_count();
  const HostParticles now = p.download();
  std::vector<Vec3> reference = built.pos;  // the old ones at the build, the newcomers where they are
  reference.insert(reference.end(), newcomers.pos.begin(), newcomers.pos.end());
  if (c.builds > 1) reference = now.pos;    // a build lists from where they are now
  const PairSet listed = listed_pairs(list, now, c.broken);
  const PairSet expected = pairs_within(now, reference, skin, box);
  for (const auto& q : expected) c.missing += listed.count(q) == 0;
  for (const auto& q : listed) c.extra += expected.count(q) == 0;
  c.pairs = listed.size();
  const PairSet at_current = pairs_within(now, now.pos, skin, box);
  for (const auto& q : expected) c.moved_pairs += at_current.count(q) == 0;
  if (c.builds > 1) return c;
  const std::vector<int> rows = list.row_start.to_host(), part = list.partner.to_host();
  const std::vector<Vec3> sh = list.shear.to_host();
  const std::vector<std::uint8_t> tc = list.touching.to_host();
  for (std::size_t i = 0; i < now.size(); ++i)
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const std::size_t j = std::size_t(part[std::size_t(k)]);
      const auto key = ids_of(now, i, j);
      const auto it = history.find(key);
      if (it == history.end()) {
        ++c.new_pairs;
        c.new_pairs_with_history += norm2(sh[std::size_t(k)]) != 0.0 || tc[std::size_t(k)] != 0;
        continue;
      }
      const Vec3 s = now.id[i] < now.id[j] ? sh[std::size_t(k)] : -sh[std::size_t(k)];
      c.springs_lost += std::memcmp(&s, &it->second.first, sizeof(Vec3)) != 0 || tc[std::size_t(k)] != it->second.second;
    }
  return c;
}

}  // namespace

// 20 newcomers join 3000 listed spheres that have moved since the build:
// the list is what brute force finds at the build positions (pairs at the
// current positions would differ: the test would see a search from there),
// nothing is built, old pairs keep their springs and flags, new ones start
// at zero. Open and fully periodic (newcomers pair across the faces).
TEST(NeighborAppend, ListsTheNewcomersPairsFromTheBuildPositions) {
  for (int axes : {0, 3}) {
    const AppendCheck c = append_to_a_cloud(axes, 20, 1e-3);
    SCOPED_TRACE(axes ? "periodic" : "open");
    EXPECT_EQ(c.builds, 1);
    EXPECT_EQ(c.appends, 1);
    EXPECT_EQ(c.broken, 0u);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_EQ(c.extra, 0u);
    EXPECT_GT(c.pairs, 5000u);        // 3000 spheres: about 7,400 pairs within 2.2 mm
    EXPECT_GT(c.new_pairs, 20u);      // 20 x about 6.5 listed partners each
    EXPECT_GT(c.moved_pairs, 100u);   // the build positions matter
    EXPECT_EQ(c.springs_lost, 0u);
    EXPECT_EQ(c.new_pairs_with_history, 0u);
  }
}

// More newcomers than kMaxAppended at once, or one larger than the coarsest
// level holds, and the list is built instead (from the current positions).
TEST(NeighborAppend, BuildsInsteadForManyOrLargerNewcomers) {
  const AppendCheck many = append_to_a_cloud(0, int(NeighborList::kMaxAppended) + 1, 1e-3);
  EXPECT_EQ(many.builds, 2);
  EXPECT_EQ(many.appends, 0);
  EXPECT_EQ(many.missing + many.extra + many.broken, 0u);
  const AppendCheck larger = append_to_a_cloud(3, 1, 1.2e-3);
  EXPECT_EQ(larger.builds, 2);
  EXPECT_EQ(larger.appends, 0);
  EXPECT_EQ(larger.missing + larger.extra + larger.broken, 0u);
}

namespace {

// A feed of 1 mm spheres at 10,000 per second into the lower 10 mm of a
// 20 mm square box, falling at 0.5 m/s onto the floor and each other.
Scene fed_box() {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3, 0.02));
  s.settings.contact.rolling = RollingModel::elastic_plastic;  // rolling springs carried too
  s.settings.gravity = {0, 0, -9.81};
  const double side = 0.02;
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane({0, 0, 0}, n, 0));
    if (n.z == 0.0) s.walls.push_back(plane({side, side, 0}, n, 0));
  }
  InsertionSpec feed;
  feed.size = SizeDistribution::fixed(2e-3);
  feed.density = 2500.0;
  feed.lo = {0, 0, 0};
  feed.hi = {side, side, 0.01};
  feed.velocity = {0, 0, -0.5};
  feed.rate = 10000.0;
  feed.seed = 11;
  s.settings.insertions.push_back(feed);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], 1e-3);
  s.settings.skin = 0.5e-3;
  return s;
}

}  // namespace

// The feed appends almost every sphere without a build; at every step every
// touching pair is listed (among them pairs of spheres appended since the
// last build: what an incomplete append would miss), and at the end the
// forces equal those from a list built afresh from the same state, to
// rounding (1e-12 of the largest: the sums run in another order).
TEST(NeighborAppend, FeedOntoAPileListsEveryTouchingPair) {
  DemSystem sys = fed_box().make();
  std::size_t first_newcomer = 0;  // particles at or after it came since the last build
  long builds = sys.neighbors().rebuild_count();
  std::size_t touching_pairs = 0, newcomer_contacts = 0, unlisted = 0;
  for (int step = 0; step < 3000; ++step) {
    sys.step();
    if (sys.neighbors().rebuild_count() != builds) {
      builds = sys.neighbors().rebuild_count();
      first_newcomer = sys.particles().size();
    }
    if (step % 2 != 0) continue;
    const HostParticles p = sys.particles().download();
    std::size_t broken = 0;
    const PairSet listed = listed_pairs(sys.neighbors(), p, broken);
    ASSERT_EQ(broken, 0u) << "step " << step;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double cut = p.radius[i] + p.radius[j];
        if (norm2(p.pos[i] - p.pos[j]) >= cut * cut) continue;
        ++touching_pairs;
        newcomer_contacts += j >= first_newcomer;
        unlisted += listed.count(ids_of(p, i, j)) == 0;
      }
  }
  const long inserted = sys.inserters()[0].inserted();
  std::printf("  %ld inserted, %ld appends, %ld builds; %zu touching pairs seen, %zu with a newcomer, %zu unlisted\n",
              inserted, sys.neighbors().append_count(), sys.neighbors().rebuild_count(), touching_pairs,
              newcomer_contacts, unlisted);
  EXPECT_GT(inserted, 400);
  EXPECT_GT(sys.neighbors().append_count(), inserted / 2);  // most come alone, between builds
  EXPECT_LT(sys.neighbors().rebuild_count(), sys.neighbors().append_count());
  EXPECT_GT(newcomer_contacts, 100u);
  EXPECT_EQ(unlisted, 0u);

  DemSystem rebuilt = fed_box().make();
  rebuilt.restore(sys.save());
  rebuilt.rebuild_neighbor_list();
  sys.recompute_forces();
  rebuilt.recompute_forces();
  const HostParticles a = sys.particles_by_id(), b = rebuilt.particles_by_id();
  ASSERT_EQ(a.size(), b.size());
  const auto [largest, worst, largest_torque, worst_torque] = force_difference(a, b);
  ASSERT_GT(largest_torque, 0.0);
  EXPECT_LT(worst, 1e-12 * largest);
  EXPECT_LT(worst_torque, 1e-12 * largest_torque);
}
