// The multi-level neighbour search: the list against brute force for
// polydisperse clouds (open and periodic), independence of the thread count,
// and contact history across rebuilds in a 10:1 bidisperse pile.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <omp.h>
#include <random>
#include <set>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

struct Cloud {
  HostParticles particles;
  PeriodicBox box;
  double skin = 0.0;
};

enum class Sizes { mono, bimodal, log_uniform };

// n spheres at uniform random positions in [0, side)^3 (overlaps allowed: only
// the list is tested). bimodal: a fraction `small_fraction` of radius r_lo,
// the others r_hi; log_uniform: ln r uniform in [ln r_lo, ln r_hi].
Cloud random_cloud(int n, double side, Sizes sizes, double r_lo, double r_hi, double small_fraction, double skin,
                   int periodic_axes, unsigned seed) {
  Cloud c;
  c.skin = skin;
  c.box.lo = {0, 0, 0};
  c.box.hi = {side, side, side};
  for (int d = 0; d < periodic_axes; ++d) c.box.periodic[d] = true;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const Vec3 x{side * u(rng), side * u(rng), side * u(rng)};
    double r = r_hi;
    if (sizes == Sizes::bimodal) r = u(rng) < small_fraction ? r_lo : r_hi;
    if (sizes == Sizes::log_uniform) r = r_lo * std::exp(std::log(r_hi / r_lo) * u(rng));
    c.particles.add(c.box.wrap(x), {}, r, 2700.0, 0, i);
  }
  return c;
}

struct Built {
  HostParticles sorted;  // the particles in list order
  std::vector<int> rows, partner, reverse_start, reverse_pair;
  int levels = 0;
};

Built build(const Cloud& c, int max_levels = 0) {
  Particles p;
  p.upload(c.particles);
  WallContacts walls;
  walls.reset(c.particles.size(), 0);
  NeighborList list(c.skin, c.box, max_levels);
  list.rebuild(p, walls);
  Built b;
  b.sorted = p.download();
  b.rows = list.row_start.to_host();
  b.partner = list.partner.to_host();
  b.reverse_start = list.reverse_start.to_host();
  b.reverse_pair = list.reverse_pair.to_host();
  b.levels = list.level_count();
  return b;
}

using PairSet = std::set<std::pair<std::int64_t, std::int64_t>>;

// The listed pairs by ids; checks the CSR structure (j > i, partner ids,
// reverse view) on the way and counts pairs listed more than once.
PairSet listed_pairs(const Built& b, std::size_t& duplicates, std::size_t& bad_structure) {
  PairSet out;
  duplicates = bad_structure = 0;
  const std::size_t n = b.sorted.size();
  for (std::size_t i = 0; i < n; ++i)
    for (int k = b.rows[i]; k < b.rows[i + 1]; ++k) {
      const int j = b.partner[std::size_t(k)];
      if (j <= int(i) || std::size_t(j) >= n) ++bad_structure;
      const std::int64_t a = b.sorted.id[i], c = b.sorted.id[std::size_t(j)];
      if (!out.insert({std::min(a, c), std::max(a, c)}).second) ++duplicates;
    }
  // Reverse view: the slots of partner j name the pairs whose partner is
  // j, every pair once, in pair order.
  const std::size_t m = b.partner.size();
  std::vector<int> seen(m, 0);
  if (b.reverse_pair.size() != m || b.reverse_start.size() != n + 1) return ++bad_structure, out;
  for (std::size_t j = 0; j < n; ++j)
    for (int q = b.reverse_start[j]; q < b.reverse_start[j + 1]; ++q) {
      const int k = b.reverse_pair[std::size_t(q)];
      if (k < 0 || std::size_t(k) >= m || b.partner[std::size_t(k)] != int(j) || seen[std::size_t(k)]++ ||
          (q > b.reverse_start[j] && k <= b.reverse_pair[std::size_t(q) - 1]))
        ++bad_structure;
    }
  for (int s : seen)
    if (s != 1) ++bad_structure;
  return out;
}

// Every pair within r_i + r_j + skin (nearest image), by ids.
PairSet brute_force_pairs(const Cloud& c) {
  PairSet out;
  const HostParticles& p = c.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + c.skin;
      if (norm2(c.box.minimum_image(p.pos[i] - p.pos[j])) < cut * cut)
        out.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
  return out;
}

// The list equals the brute-force list: same set, nothing twice; reports
// the pairs by kind (both below the middle size, across it, both above).
void expect_matches_brute_force(const Cloud& c, const char* name, int expected_levels, int max_levels = 0) {
  const Built b = build(c, max_levels);
  std::size_t duplicates = 0, bad = 0;
  const PairSet listed = listed_pairs(b, duplicates, bad);
  const PairSet expected = brute_force_pairs(c);
  std::size_t missing = 0, extra = 0;
  for (const auto& q : expected) missing += listed.count(q) == 0;
  for (const auto& q : listed) extra += expected.count(q) == 0;
  double r_lo = INFINITY, r_hi = 0.0;
  for (double r : c.particles.radius) {
    r_lo = std::fmin(r_lo, r);
    r_hi = std::fmax(r_hi, r);
  }
  const double r_mid = std::sqrt(r_lo * r_hi);
  std::size_t kinds[3] = {0, 0, 0};
  for (const auto& q : expected) {
    const int big = int(c.particles.radius[std::size_t(q.first)] > r_mid) +
                    int(c.particles.radius[std::size_t(q.second)] > r_mid);
    ++kinds[big];
  }
  std::printf("  %s: %zu particles, %d levels, %zu pairs (%zu small-small, %zu small-large, %zu large-large), "
              "%zu missing, %zu extra, %zu twice\n",
              name, c.particles.size(), b.levels, expected.size(), kinds[0], kinds[1], kinds[2], missing, extra,
              duplicates);
  EXPECT_EQ(b.levels, expected_levels) << name;
  EXPECT_EQ(bad, 0u) << name;
  EXPECT_EQ(duplicates, 0u) << name;
  EXPECT_EQ(missing, 0u) << name;
  EXPECT_EQ(extra, 0u) << name;
  EXPECT_EQ(listed.size(), expected.size()) << name;
  EXPECT_GT(expected.size(), 2000u) << name;
}

}  // namespace

// Size ratio 1: one level, as the uniform bins were.
TEST(NeighborSearch, MonodisperseMatchesBruteForce) {
  expect_matches_brute_force(random_cloud(3000, 0.03, Sizes::mono, 1e-3, 1e-3, 0.0, 0.2e-3, 0, 1), "ratio 1, open", 1);
  expect_matches_brute_force(random_cloud(3000, 0.03, Sizes::mono, 1e-3, 1e-3, 0.0, 0.2e-3, 3, 2),
                             "ratio 1, periodic xyz", 1);
}

// Size ratio 3 (equal numbers): two levels.
TEST(NeighborSearch, Ratio3MatchesBruteForce) {
  expect_matches_brute_force(random_cloud(3000, 0.04, Sizes::bimodal, 1e-3, 3e-3, 0.5, 0.2e-3, 0, 3),
                             "ratio 3, open", 2);
  expect_matches_brute_force(random_cloud(3000, 0.04, Sizes::bimodal, 1e-3, 3e-3, 0.5, 0.2e-3, 1, 4),
                             "ratio 3, periodic x", 2);
}

// Size ratio 10, 90% small by number: the candidate levels in between are
// empty and dropped, two remain.
TEST(NeighborSearch, Ratio10MatchesBruteForce) {
  expect_matches_brute_force(random_cloud(4000, 0.014, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, 0, 5),
                             "ratio 10, open", 2);
  expect_matches_brute_force(random_cloud(4000, 0.014, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, 2, 6),
                             "ratio 10, periodic xy", 2);
  expect_matches_brute_force(random_cloud(4000, 0.014, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, 3, 7),
                             "ratio 10, periodic xyz", 2);
}

// A continuous log-uniform spread over a factor 10: h from 0.5 to 4.1 mm,
// four levels.
TEST(NeighborSearch, LogUniformSpreadMatchesBruteForce) {
  expect_matches_brute_force(random_cloud(4000, 0.016, Sizes::log_uniform, 0.2e-3, 2e-3, 0.0, 0.1e-3, 0, 8),
                             "log-uniform 10, open", 4);
  expect_matches_brute_force(random_cloud(4000, 0.016, Sizes::log_uniform, 0.2e-3, 2e-3, 0.0, 0.1e-3, 3, 9),
                             "log-uniform 10, periodic xyz", 4);
  // Forcing one level (bins of the largest size) lists the same pairs.
  expect_matches_brute_force(random_cloud(4000, 0.016, Sizes::log_uniform, 0.2e-3, 2e-3, 0.0, 0.1e-3, 3, 9),
                             "log-uniform 10, periodic xyz, one level forced", 1, 1);
}

// One particle very far away: an open axis 10 km long would need more than
// 2^20 cells of every level, so the cells there are widened; still exact.
TEST(NeighborSearch, FarOutlierStillMatchesBruteForce) {
  Cloud c = random_cloud(4000, 0.014, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, 0, 10);
  c.particles.pos.back() = {1e4, 0.005, 0.005};
  expect_matches_brute_force(c, "ratio 10 with an outlier 10 km away", 2);
}

// A dense cluster in a large, sparsely filled box: the fine level's grid
// (400^3 cells of 0.5 mm) is beyond the dense budget and found through the
// hash table of occupied cells, the coarse one stays dense; open and
// periodic. Both kinds of lookup give the brute-force list.
TEST(NeighborSearch, SparseDomainUsesHashedCellsAndStillMatches) {
  for (int periodic_axes : {0, 3}) {
    Cloud c = random_cloud(1000, 0.2, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, periodic_axes, 12);
    const Cloud cluster = random_cloud(3000, 0.014, Sizes::bimodal, 0.2e-3, 2e-3, 0.9, 0.1e-3, 0, 13);
    for (std::size_t k = 0; k < cluster.particles.size(); ++k) {
      // Straddling the lo faces when periodic.
      const Vec3 x = cluster.particles.pos[k] + Vec3{0.193, 0.193, 0.193};
      c.particles.add(c.box.wrap(x), {}, cluster.particles.radius[k], 2700.0, 0, std::int64_t(c.particles.size()));
    }
    Particles p;
    p.upload(c.particles);
    WallContacts walls;
    walls.reset(c.particles.size(), 0);
    NeighborList list(c.skin, c.box);
    list.rebuild(p, walls);
    ASSERT_EQ(list.level_count(), 2);
    EXPECT_LT(list.levels().dense_offset[0], 0) << "the fine level should be hashed";
    EXPECT_GE(list.levels().dense_offset[1], 0) << "the coarse level should be dense";
    expect_matches_brute_force(c, periodic_axes ? "cluster in a 0.2 m periodic box" : "cluster in a 0.2 m box", 2);
  }
}

// The same list (particle order, rows, partners, reverse view) on 1 and 2
// OpenMP threads.
TEST(NeighborSearch, OneAndTwoThreadsBuildTheSameList) {
  const int saved = omp_get_max_threads();
  const Cloud c = random_cloud(4000, 0.016, Sizes::log_uniform, 0.2e-3, 2e-3, 0.0, 0.1e-3, 3, 11);
  omp_set_num_threads(1);
  const Built one = build(c);
  omp_set_num_threads(2);
  const Built two = build(c);
  omp_set_num_threads(saved);
  EXPECT_EQ(one.levels, 4);
  EXPECT_EQ(one.sorted.id, two.sorted.id);
  EXPECT_EQ(one.rows, two.rows);
  EXPECT_EQ(one.partner, two.partner);
  EXPECT_EQ(one.reverse_start, two.reverse_start);
  EXPECT_EQ(one.reverse_pair, two.reverse_pair);
  EXPECT_GT(one.partner.size(), 5000u);
}

namespace {

constexpr double kLarge = 2e-3, kSmall = 0.2e-3;

// A 10:1 bidisperse pile: 3 x 3 large spheres (r 2 mm) resting on a floor in
// a 13.2 mm square box, and 26 x 26 x 3 small ones (r 0.2 mm) raining onto
// them at 0.3 m/s, frictional, with elastic-plastic rolling springs.
Scene bidisperse_pile(double skin) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.5, 0.05));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  s.settings.gravity = {0, 0, -9.81};
  const double side = 13.2e-3;
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane({0, 0, 0}, n, 0));
    if (n.z == 0.0) s.walls.push_back(plane({side, side, 0}, n, 0));
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.add_sphere({4.4e-3 * (i + 0.5), 4.4e-3 * (j + 0.5), kLarge * 1.01}, {}, kLarge);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 26; ++j)
      for (int i = 0; i < 26; ++i)
        s.add_sphere({0.35e-3 + 0.5e-3 * i, 0.35e-3 + 0.5e-3 * j, 4.4e-3 + 0.5e-3 * k}, {u(rng), u(rng), -0.3 + u(rng)},
                     kSmall);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], kSmall);
  s.settings.skin = skin;
  return s;
}

// Touching small-large pairs with a non-zero tangential spring.
std::size_t cross_springs(const std::map<std::pair<std::int64_t, std::int64_t>, ContactHistory>& h) {
  std::size_t n = 0;
  for (const auto& [ids, c] : h) n += (ids.first < 9) != (ids.second < 9);  // ids 0-8 are the large spheres
  return n;
}

double max_position_difference(const HostParticles& a, const HostParticles& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::fmax(worst, norm(a.pos[i] - b.pos[i]));
  return worst;
}

}  // namespace

// A forced rebuild in the middle of the splash re-sorts the particles; every
// spring, the small-large ones included, is exactly what it was, by ids and
// orientation.
TEST(NeighborSearch, BidisperseHistorySurvivesARebuild) {
  DemSystem sys = bidisperse_pile(0.05e-3).make();
  sys.run(2000);
  EXPECT_EQ(sys.neighbors().level_count(), 2);
  const auto before = history_by_ids(sys);
  const std::vector<std::int64_t> order_before = sys.particles().id.to_host();
  sys.rebuild_neighbor_list();
  const std::vector<std::int64_t> order_after = sys.particles().id.to_host();
  const auto after = history_by_ids(sys);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < order_before.size(); ++i) moved += order_before[i] != order_after[i];
  std::printf("  %zu springs, %zu of them small-large; %zu particles re-sorted\n", before.size(), cross_springs(before),
              moved);
  EXPECT_GT(moved, 50u);
  EXPECT_GT(cross_springs(before), 50u);
  ASSERT_EQ(before.size(), after.size());
  for (const auto& [ids, h] : before) {
    auto it = after.find(ids);
    ASSERT_TRUE(it != after.end()) << "pair " << ids.first << "-" << ids.second << " lost its history";
    EXPECT_EQ(std::memcmp(&h, &it->second, sizeof(ContactHistory)), 0);
  }
}

// The same pile continued twice from one state: with a small skin (the list
// is rebuilt many times, small-large contacts persisting across rebuilds)
// and with a skin so wide (1.5 mm, 7.5 small radii) that the list is never
// rebuilt. Were a spring lost
// or flipped at a rebuild, the two would part by far more than round-off.
TEST(NeighborSearch, BidisperseRebuildsMatchARunWithoutRebuilds) {
  DemSystem often = bidisperse_pile(0.02e-3).make();
  often.run(2000);
  DemSystem never = bidisperse_pile(1.5e-3).make();
  never.restore(often.save());
  never.rebuild_neighbor_list();  // with its own skin; history carried by ids
  EXPECT_EQ(often.neighbors().level_count(), 2);
  EXPECT_EQ(never.neighbors().level_count(), 2);
  const long rebuilds_often = often.neighbors().rebuild_count(), rebuilds_never = never.neighbors().rebuild_count();
  const std::size_t cross_at_start = cross_springs(history_by_ids(often));
  often.run(300);
  never.run(300);
  const long extra_often = often.neighbors().rebuild_count() - rebuilds_often;
  const long extra_never = never.neighbors().rebuild_count() - rebuilds_never;
  const auto ho = history_by_ids(often), hn = history_by_ids(never);
  double worst_spring = 0.0, scale = 0.0;
  for (const auto& [ids, h] : ho) {
    auto it = hn.find(ids);
    ASSERT_TRUE(it != hn.end());
    worst_spring = std::fmax(worst_spring, norm(h.shear - it->second.shear));
    scale = std::fmax(scale, norm(h.shear));
  }
  const double dx = max_position_difference(often.particles_by_id(), never.particles_by_id());
  std::printf("  300 steps: %ld rebuilds against %ld; %zu small-large springs at the start, %zu at the end; "
              "positions differ by %.2e m, springs by %.2e of the largest (%.2e m)\n",
              extra_often, extra_never, cross_at_start, cross_springs(ho), dx, worst_spring / scale, scale);
  EXPECT_GE(extra_often, 5);
  EXPECT_EQ(extra_never, 0);
  EXPECT_GT(cross_springs(ho), 50u);
  EXPECT_EQ(ho.size(), hn.size());
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(worst_spring, 1e-9 * scale);
}

// The row owner of a pair is the partner that sorts first, and a finer level
// sorts before a coarser one. Removing the one large sphere (r 2 mm) from a
// mixed pile of r 0.2 and 0.4 mm turns three levels into one, so the pairs of
// a small and a medium sphere whose medium one now sorts first change owner
// (40 of 200 springs here); every spring, seen from the smaller id, stays
// exactly the same (in storage it is reversed for those that changed owner).
TEST(NeighborSearch, ChangeOfLevelsKeepsSpringOrientation) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.5, 0.05));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  s.settings.gravity = {0, 0, -9.81};
  const double side = 6.6e-3;
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane({0, 0, 0}, n, 0));
    if (n.z == 0.0) s.walls.push_back(plane({side, side, 0}, n, 0));
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i)
        s.add_sphere({0.5e-3 + 0.65e-3 * i, 0.5e-3 + 0.65e-3 * j, 0.5e-3 + 0.65e-3 * k}, {u(rng), u(rng), -0.3 + u(rng)},
                     (i + j + k) % 2 ? 0.4e-3 : 0.2e-3);
  s.add_sphere({3.3e-3, 3.3e-3, 12e-3}, {}, 2e-3);  // the large one, well above the others
  const std::int64_t large_id = s.particles.id.back();
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], 0.2e-3);
  s.settings.skin = 0.1e-3;
  DemSystem sys = s.make();
  sys.run(2000);
  EXPECT_EQ(sys.neighbors().level_count(), 3);
  auto owners = [](DemSystem& d) {
    const HostParticles p = d.particles().download();
    const std::vector<int> rows = d.neighbors().row_start.to_host(), part = d.neighbors().partner.to_host();
    std::map<std::pair<std::int64_t, std::int64_t>, std::int64_t> out;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = rows[i]; k < rows[i + 1]; ++k) {
        const std::int64_t a = p.id[i], b = p.id[std::size_t(part[std::size_t(k)])];
        out[{std::min(a, b), std::max(a, b)}] = a;
      }
    return out;
  };
  const auto before = history_by_ids(sys);
  const auto owner_before = owners(sys);
  sys.remove_particles({large_id});  // a compaction: the levels stay until the next build
  sys.rebuild_neighbor_list();
  EXPECT_EQ(sys.neighbors().level_count(), 1);
  const auto after = history_by_ids(sys);
  const auto owner_after = owners(sys);
  std::size_t flipped = 0, compared = 0;
  for (const auto& [ids, h] : before) {
    if (ids.first == large_id || ids.second == large_id) continue;
    auto it = after.find(ids);
    ASSERT_TRUE(it != after.end()) << "pair " << ids.first << "-" << ids.second << " lost its history";
    EXPECT_EQ(std::memcmp(&h, &it->second, sizeof(ContactHistory)), 0);
    ++compared;
    flipped += owner_before.at(ids) != owner_after.at(ids);
  }
  std::printf("  %zu springs compared, %zu of them changed row owner\n", compared, flipped);
  EXPECT_GT(compared, 150u);
  EXPECT_GT(flipped, 20u);
}

// Removing spheres (an outlet, remove_particles) compacts the list instead of
// rebuilding it: no build is counted, the pairs among the kept spheres are
// the list's before (by ids), every spring is exactly what it was, and the
// forces equal those after a full rebuild of the same state to round-off
// (the same pairs summed in another order: 1e-12 of the largest force is
// four orders above double round-off over ~10 contacts, and far below any
// missing or doubled contact).
TEST(NeighborSearch, RemovalCompactsTheListWithItsSpringsAndForces) {
  DemSystem sys = bidisperse_pile(0.05e-3).make();
  sys.run(2000);
  const HostParticles p0 = sys.particles().download();
  std::vector<std::int64_t> doomed;
  for (std::size_t i = 0; i < p0.size(); i += 7) doomed.push_back(p0.id[i]);  // both sizes, all over the pile
  const std::set<std::int64_t> gone(doomed.begin(), doomed.end());
  auto pairs_by_ids = [](DemSystem& d) {
    const HostParticles p = d.particles().download();
    const std::vector<int> rows = d.neighbors().row_start.to_host(), part = d.neighbors().partner.to_host();
    std::set<std::pair<std::int64_t, std::int64_t>> out;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = rows[i]; k < rows[i + 1]; ++k) {
        const std::int64_t a = p.id[i], b = p.id[std::size_t(part[std::size_t(k)])];
        out.insert({std::min(a, b), std::max(a, b)});
      }
    return out;
  };
  std::set<std::pair<std::int64_t, std::int64_t>> expected_pairs;
  for (const auto& ids : pairs_by_ids(sys))
    if (!gone.count(ids.first) && !gone.count(ids.second)) expected_pairs.insert(ids);
  auto expected_springs = history_by_ids(sys);
  for (auto it = expected_springs.begin(); it != expected_springs.end();)
    it = gone.count(it->first.first) || gone.count(it->first.second) ? expected_springs.erase(it) : std::next(it);
  const long builds = sys.neighbors().rebuild_count(), compactions = sys.neighbors().compaction_count();
  DemSystem rebuilt = bidisperse_pile(0.05e-3).make();
  rebuilt.restore(sys.save());

  sys.remove_particles(doomed);
  EXPECT_EQ(sys.neighbors().rebuild_count(), builds);
  EXPECT_EQ(sys.neighbors().compaction_count(), compactions + 1);
  EXPECT_EQ(sys.particles().size(), p0.size() - doomed.size());
  EXPECT_TRUE(pairs_by_ids(sys) == expected_pairs);
  const auto springs = history_by_ids(sys);
  ASSERT_EQ(springs.size(), expected_springs.size());
  ASSERT_GT(springs.size(), 100u);
  for (const auto& [ids, h] : expected_springs)
    EXPECT_EQ(std::memcmp(&h, &springs.at(ids), sizeof(ContactHistory)), 0) << ids.first << "-" << ids.second;

  rebuilt.remove_particles(doomed);
  rebuilt.rebuild_neighbor_list();
  sys.recompute_forces();
  rebuilt.recompute_forces();
  const HostParticles a = sys.particles_by_id(), b = rebuilt.particles_by_id();
  ASSERT_EQ(a.size(), b.size());
  const auto [largest, worst, largest_torque, worst_torque] = force_difference(a, b);
  ASSERT_GT(largest, 0.0);
  EXPECT_LT(worst, 1e-12 * largest);
  EXPECT_LT(worst_torque, 1e-12 * largest_torque);
}

// A checkpoint of a multi-level run continues bit for bit.
TEST(NeighborSearch, BidisperseSaveAndRestoreContinueBitForBit) {
  const Scene s = bidisperse_pile(0.05e-3);
  DemSystem a = s.make();
  a.run(600);
  DemSystem b = s.make();
  b.restore(a.save());
  a.run(300);
  b.run(300);
  const HostParticles pa = a.particles_by_id(), pb = b.particles_by_id();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(std::memcmp(&pa.pos[i], &pb.pos[i], sizeof(Vec3)), 0) << "particle " << i;
    ASSERT_EQ(std::memcmp(&pa.omega[i], &pb.omega[i], sizeof(Vec3)), 0) << "particle " << i;
  }
  EXPECT_EQ(a.neighbors().rebuild_count(), b.neighbors().rebuild_count());
}

// The bidisperse pile gives bit-identical states on 1 and 2 threads.
TEST(NeighborSearch, BidispersePileIsTheSameOnOneAndTwoThreads) {
  const int saved = omp_get_max_threads();
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    DemSystem sys = bidisperse_pile(0.05e-3).make();
    sys.run(800);
    return sys.particles_by_id();
  };
  const HostParticles one = run(1), two = run(2);
  omp_set_num_threads(saved);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(std::memcmp(&one.pos[i], &two.pos[i], sizeof(Vec3)), 0) << "particle " << i;
    ASSERT_EQ(std::memcmp(&one.vel[i], &two.vel[i], sizeof(Vec3)), 0) << "particle " << i;
    ASSERT_EQ(std::memcmp(&one.omega[i], &two.omega[i], sizeof(Vec3)), 0) << "particle " << i;
  }
}

// Pairs placed at the cutoff r_i + r_j + skin to within a few units in the
// last place, in random directions: the list holds exactly those whose
// rounding-exact squared distance (core/exact_math.hpp, as the search
// evaluates it) is below the squared cutoff, and the count and fill passes
// agree on every one (a disagreement would throw). On the CPU this is a
// consistency test of the search against its own arithmetic; on a GPU
// (scripts/gpu-check) it shows the device decides borderline pairs as the
// host does, FMA contraction notwithstanding.
TEST(NeighborList, BorderlinePairsAreDecidedByExactArithmetic) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.3));
  const double r = 1e-3, skin = 0.3e-3, cut = 2 * r + skin;
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss;
  int pairs = 0;
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 12; ++b) {
      const Vec3 c{0.02 * a, 0.02 * b, 0.0};
      Vec3 dir{gauss(rng), gauss(rng), gauss(rng)};
      dir = (1.0 / norm(dir)) * dir;
      const int ulps = (a * 12 + b) % 9 - 4;  // -4 .. +4 units of 2^-52 relative
      const double sep = cut * (1.0 + ulps * 0x1p-52);
      s.add_sphere(c, {}, r);
      s.add_sphere(c + sep * dir, {}, r);
      ++pairs;
    }
  s.settings.time_step = 1e-6;
  s.settings.skin = skin;
  DemSystem sys = s.make();
  const HostParticles p = sys.particles().download();
  const std::vector<int> rows = sys.neighbors().row_start.to_host();
  const std::vector<int> partner = sys.neighbors().partner.to_host();
  std::set<std::pair<std::int64_t, std::int64_t>> listed;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const std::int64_t u = p.id[i], v = p.id[std::size_t(partner[std::size_t(k)])];
      listed.insert({std::min(u, v), std::max(u, v)});
    }
  const std::vector<std::size_t> at = p.index_by_id();
  int inside = 0, outside = 0;
  for (int q = 0; q < pairs; ++q) {
    const std::size_t i = at[std::size_t(2 * q)], j = at[std::size_t(2 * q + 1)];
    const double c = p.radius[i] + p.radius[j] + skin;
    const bool within = exact_norm2(p.pos[i] - p.pos[j]) < exact_mul(c, c);
    within ? ++inside : ++outside;
    EXPECT_EQ(listed.count({2 * q, 2 * q + 1}), within ? 1u : 0u) << "pair " << q;
  }
  EXPECT_EQ(listed.size(), std::size_t(inside));
  // Both sides of the boundary are exercised.
  EXPECT_GT(inside, 20);
  EXPECT_GT(outside, 20);
}

// A list too long to index (more than 2^31 - 1 pairs) or to hold in the
// memory there is (here: 10^6 pairs at 174 bytes in 100 MB) is refused
// before it is allocated, with the count and the cause (the skin); one that fits is
// not. (A skin of 1e300 lists every pair; such a list on a large bed would
// otherwise overflow the int row index or end in std::bad_alloc.)
TEST(NeighborList, PairCountBeyondWhatFitsIsRefusedNamingTheSkin) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  for (int i = 0; i < 4; ++i) s.add_sphere({0.01 * i, 0.0, 0.0}, {}, 1e-3);
  s.settings.time_step = 1e-6;
  DemSystem sys = s.make();
  const NeighborList& list = sys.neighbors();
  for (const std::int64_t pairs : {std::int64_t(3000000000), std::int64_t(1000000000000)}) {
    try {
      list.check_pair_count(sys.particles(), pairs);
      ADD_FAILURE() << pairs << " pairs accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::to_string(pairs) + " pairs"), std::string::npos) << what;
      EXPECT_NE(what.find("[neighbor] skin"), std::string::npos) << what;
    }
  }
  // Within the index but not within 100 MB: 10^6 pairs at 106 bytes.
  try {
    list.check_pair_count(sys.particles(), 1000000, 1e8);
    ADD_FAILURE() << "10^6 pairs accepted in 100 MB";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("needs about 0.106 GB of memory"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(list.check_pair_count(sys.particles(), 1000000, 1e9));
  EXPECT_NO_THROW(list.check_pair_count(sys.particles(), 1000));
}

// Rolling springs are held per pair only for the elastic-plastic rolling
// model (the only one that reads them: 24 bytes a pair saved otherwise),
// and a list with them restores into a system without them, which drops
// them.
TEST(NeighborList, RollingSpringsOnlyForTheModelThatReadsThem) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3, 0.05));
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) s.add_sphere({0.0021 * i, 0.0021 * j, 0.0}, {}, 1e-3);
  s.settings.time_step = 1e-6;
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  DemSystem epsd = s.make();
  epsd.run(3);
  ASSERT_GT(epsd.neighbors().pair_count(), 0u);
  EXPECT_EQ(epsd.neighbors().rolling_spring.size(), epsd.neighbors().pair_count());
  s.settings.contact.rolling = RollingModel::constant_torque;
  DemSystem ct = s.make();
  ct.run(3);
  EXPECT_EQ(ct.neighbors().pair_count(), epsd.neighbors().pair_count());
  EXPECT_EQ(ct.neighbors().rolling_spring.size(), 0u);
  DemSystem from_epsd = s.make();
  EXPECT_NO_THROW(from_epsd.restore(epsd.save()));
  EXPECT_EQ(from_epsd.neighbors().rolling_spring.size(), 0u);
  from_epsd.run(2);
}
