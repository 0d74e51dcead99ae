// Host-cell search: the nearest cell centre to a particle, on unstructured
// and strongly graded meshes, exactly and at a cost that does not grow with
// the grading.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "coupling/cell_locator.hpp"

using namespace winnow;

namespace {

int brute_force_nearest(const std::vector<Vec3>& c, Vec3 q) {
  int best = -1;
  double d2 = 1e300;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (norm2(q - c[k]) < d2) {
      d2 = norm2(q - c[k]);
      best = int(k);
    }
  return best;
}

// Centres of an n^3 grid of unit cells, each moved randomly by up to 40% of
// a cell (an unstructured, perturbed mesh).
std::vector<Vec3> perturbed_centres(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  std::vector<Vec3> c;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) c.push_back({i + 0.5 + jitter(rng), j + 0.5 + jitter(rng), k + 0.5 + jitter(rng)});
  return c;
}

}  // namespace

// 20,000 random points in and around a perturbed 24^3 mesh: the tree's
// nearest centre is the brute-force one every time.
TEST(CellLocator, FindsTheNearestCentreOnAPerturbedMesh) {
  std::mt19937_64 rng(7);
  const std::vector<Vec3> centres = perturbed_centres(24, rng);
  const CellLocator locator(centres);
  std::uniform_real_distribution<double> u(-2.0, 26.0);
  for (int q = 0; q < 20000; ++q) {
    const Vec3 x{u(rng), u(rng), u(rng)};
    const NearestCell found = nearest_cell(locator.host_view(), x);
    const int expected = brute_force_nearest(centres, x);
    ASSERT_EQ(norm2(x - centres[std::size_t(found.cell)]), norm2(x - centres[std::size_t(expected)])) << q;
  }
}

// A locally refined mesh (as octree meshers make them near a wall): 1 mm
// cubes filling 20 mm x 20 mm x 20 mm, except a 4 mm x 4 mm x 1 mm patch at
// the wall z = 0 made of 0.1 mm cubes (cells 10x smaller than the largest,
// 16,000 of them). Bins of the largest coupling length (the paper's grid)
// hold ~1,900 small cells each there: a particle in the patch would test
// the centres of 27 such bins, thousands. The tree tests a few dozen, about
// as many as on the uniform part of the mesh.
TEST(CellLocator, GradedMeshDoesNotDegradeTheSearch) {
  std::vector<Vec3> centres;
  auto in_patch = [](double x, double y, double z) { return x > 8e-3 && x < 12e-3 && y > 8e-3 && y < 12e-3 && z < 1e-3; };
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) {
        const Vec3 c{(i + 0.5) * 1e-3, (j + 0.5) * 1e-3, (k + 0.5) * 1e-3};
        if (!in_patch(c.x, c.y, c.z)) centres.push_back(c);
      }
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) centres.push_back({8e-3 + (i + 0.5) * 1e-4, 8e-3 + (j + 0.5) * 1e-4, (k + 0.5) * 1e-4});
  const CellLocator locator(centres);
  const double largest_length = std::cbrt(6.0 * 1e-9 / M_PI);  // L of a 1 mm cube, Eq. 8
  std::mt19937_64 rng(3);
  auto costs = [&](double lo, double hi, double z_lo, double z_hi, double& tree, double& bins) {
    std::uniform_real_distribution<double> u(lo, hi), uz(z_lo, z_hi);
    tree = bins = 0.0;
    const int n = 2000;
    for (int q = 0; q < n; ++q) {
      const Vec3 x{u(rng), u(rng), uz(rng)};
      const NearestCell found = nearest_cell(locator.host_view(), x);
      ASSERT_EQ(norm2(x - centres[std::size_t(found.cell)]), norm2(x - centres[std::size_t(brute_force_nearest(centres, x))]));
      tree += found.visited;
      // The paper's scan: every centre in the 27 bins of side L around x.
      const auto bin = [&](double v) { return long(std::floor(v / largest_length)); };
      for (const Vec3& c : centres)
        if (std::labs(bin(c.x) - bin(x.x)) <= 1 && std::labs(bin(c.y) - bin(x.y)) <= 1 && std::labs(bin(c.z) - bin(x.z)) <= 1)
          bins += 1.0;
    }
    tree /= n;
    bins /= n;
  };
  double tree_wall, bins_wall, tree_core, bins_core;
  costs(0.0085, 0.0115, 0.0, 0.001, tree_wall, bins_wall);
  costs(0.004, 0.016, 0.008, 0.016, tree_core, bins_core);
  std::printf("centres tested per query: in the refined patch %.0f (tree) vs %.0f (27 bins of L_max); "
              "in the uniform core %.0f vs %.0f\n", tree_wall, bins_wall, tree_core, bins_core);
  EXPECT_GT(bins_wall, 1000.0);  // what the paper's grid would cost here
  EXPECT_LT(tree_wall, 100.0);
  EXPECT_LT(tree_wall, 2.0 * tree_core);
}

// Each cell's neighbour list holds its kNeighbourCells nearest other cells,
// sorted by distance, and every cell left out lies at least the list's
// reach away: what the seeded searches' proofs rest on. Checked against
// every pair of a perturbed 12^3 mesh.
TEST(CellLocator, NeighbourListsHoldTheNearestCellsInOrder) {
  std::mt19937_64 rng(5);
  const std::vector<Vec3> centres = perturbed_centres(12, rng);
  const CellLocator locator(centres);
  const CellLocatorView t = locator.host_view();
  for (std::size_t c = 0; c < centres.size(); ++c) {
    ASSERT_EQ(t.near_count, kNeighbourCells);
    const int begin = int(c) * t.near_count, end = begin + t.near_count;
    std::vector<bool> listed(centres.size(), false);
    double last = 0.0;
    for (int k = begin; k < end; ++k) {
      const int other = t.near_cell[k];
      ASSERT_NE(std::size_t(other), c);
      const double e2 = norm2(centres[std::size_t(other)] - centres[c]);
      ASSERT_GE(e2, last) << c;
      last = e2;
      listed[std::size_t(other)] = true;
    }
    ASSERT_LE(last, t.near_reach2[c]);
    for (std::size_t o = 0; o < centres.size(); ++o)
      if (o != c && !listed[o]) {
        ASSERT_GE(norm2(centres[o] - centres[c]), t.near_reach2[c]) << c << " " << o;
      }
  }
}

// The seeded search (a particle's previous host as the guess) against brute
// force: 30,000 points of a perturbed 20^3 mesh, each seeded with the host
// of a point moved from it by up to 0.1, 1 and 4 cells (a sub-step's
// motion, a particle that crossed into a neighbour, one that jumped). The
// answer is the nearest centre every time; a guess near the point is
// decided from its neighbour list (few centres tested), a far one by the tree.
TEST(CellLocator, SeededSearchFindsTheNearestCentreFromAnyGuess) {
  std::mt19937_64 rng(9);
  const std::vector<Vec3> centres = perturbed_centres(20, rng);
  const CellLocator locator(centres);
  std::uniform_real_distribution<double> u(0.0, 20.0), unit(-1.0, 1.0);
  for (double jump : {0.1, 1.0, 4.0}) {
    double seeded = 0.0, tree = 0.0;
    const int n = 10000;
    for (int q = 0; q < n; ++q) {
      const Vec3 x{u(rng), u(rng), u(rng)};
      const Vec3 before = x + jump * Vec3{unit(rng), unit(rng), unit(rng)};
      const int guess = brute_force_nearest(centres, before);
      const NearestCell found = nearest_cell(locator.host_view(), x, guess, centres[std::size_t(guess)]);
      const int expected = brute_force_nearest(centres, x);
      ASSERT_EQ(norm2(x - centres[std::size_t(found.cell)]), norm2(x - centres[std::size_t(expected)]))
          << "jump " << jump << " point " << q;
      seeded += found.visited;
      tree += nearest_cell(locator.tree_only_host_view(), x, guess, centres[std::size_t(guess)]).visited;
    }
    std::printf("guess from a point up to %.1f cells away: %.1f centres tested (the tree alone: %.1f)\n", jump,
                seeded / n, tree / n);
    // A sub-step's motion is decided from the list: 5.8 centres against the
    // tree's 30.1 when this was written; asserted at under half. (A jump of
    // a cell costs 21.6 against 30.5; one of four scans the list in vain.)
    if (jump <= 0.1) {
      EXPECT_LT(seeded, 0.5 * tree);
    }
  }
}

// Every centre within r of a point, from its host's neighbour list, against
// brute force with the same test (exact_distance2 < r²), for radii of 0.3
// to 2.5 cells (particle_shares' support is about 1.24): when the list
// reaches far enough the sets agree exactly, and it does for most points
// at the radii the coupling uses.
TEST(CellLocator, CellsWithinARadiusFromTheHostMatchBruteForce) {
  std::mt19937_64 rng(13);
  const std::vector<Vec3> centres = perturbed_centres(16, rng);
  const CellLocator locator(centres);
  const CellLocatorView t = locator.host_view();
  std::uniform_real_distribution<double> u(0.0, 16.0);
  for (double r : {0.3, 1.24, 2.5}) {
    int decided = 0;
    const int n = 4000;
    for (int q = 0; q < n; ++q) {
      const Vec3 x{u(rng), u(rng), u(rng)};
      const int host = brute_force_nearest(centres, x);
      std::vector<int> got, want;
      if (!for_each_cell_within_from(t, x, r * r, host, [&](int c, double) { got.push_back(c); })) {
        ASSERT_TRUE(got.empty());
        continue;
      }
      ++decided;
      for (std::size_t c = 0; c < centres.size(); ++c)
        if (exact_distance2(x, centres[c]) < r * r) want.push_back(int(c));
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "radius " << r << " point " << q;
    }
    std::printf("radius %.2f cells: %d of %d points decided from the host's list\n", r, decided, n);
    if (r <= 1.24) {
      EXPECT_GT(decided, 0.8 * n) << r;
    }
  }
}

// The ball in which a host stays nearest (nearest_cell_margin2), on a
// perturbed 16^3 mesh, from the neighbour lists and from the tree alone,
// for 4,000 points in and around it: sound — 8 points at 0.999 of the
// margin from each (6 along the axes, one toward the second-nearest centre,
// one at random) all have the host as their brute-force nearest — and
// tight: the margin is the exact half-gap (|q - x_2| - |q - x_host|) / 2 to
// 1e-8 (the 1e-9 shrink and rounding) wherever the second-nearest centre is
// in the host's list: 2,765 of the 2,768 points inside the mesh's cells
// when this was written (asserted for 99 %); outside them (up to a cell
// beyond) the list's reach bounds it, smaller but still sound (85 % of all
// 4,000 points tight, the margin 0.87 of the half-gap on average).
// Halving the gap is what makes it sound: a full gap fails the 0.999
// points toward the second centre.
TEST(CellLocator, HostStaysNearestWithinItsMargin) {
  std::mt19937_64 rng(17);
  const std::vector<Vec3> centres = perturbed_centres(16, rng);
  const CellLocator locator(centres);
  std::uniform_real_distribution<double> u(-1.0, 17.0), unit(-1.0, 1.0);
  for (const CellLocatorView& t : {locator.host_view(), locator.tree_only_host_view()}) {
    int tight = 0, inside_n = 0;
    const int n = 4000;
    for (int q = 0; q < n; ++q) {
      const Vec3 x{u(rng), u(rng), u(rng)};
      const int host = brute_force_nearest(centres, x);
      const double d1 = norm(x - centres[std::size_t(host)]);
      int second = -1;
      double d2 = 1e300;
      for (std::size_t c = 0; c < centres.size(); ++c)
        if (int(c) != host && norm(x - centres[c]) < d2) {
          d2 = norm(x - centres[c]);
          second = int(c);
        }
      const double m2 = nearest_cell_margin2(t, x, host, d1 * d1);
      ASSERT_GE(m2, 0.0);
      const double m = std::sqrt(m2), exact = 0.5 * (d2 - d1);
      ASSERT_LE(m, exact * (1.0 + 1e-12)) << "point " << q;
      const bool inside = x.x > 0 && x.x < 16 && x.y > 0 && x.y < 16 && x.z > 0 && x.z < 16;
      inside_n += inside;
      tight += inside && m >= exact * (1.0 - 1e-8);
      const Vec3 toward = centres[std::size_t(second)] - x;
      const Vec3 random{unit(rng), unit(rng), unit(rng)};
      for (const Vec3& dir : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}, Vec3{0, 0, 1},
                              Vec3{0, 0, -1}, toward, random}) {
        const Vec3 y = x + (0.999 * m / norm(dir)) * dir;
        ASSERT_EQ(brute_force_nearest(centres, y), host) << "point " << q;
      }
    }
    std::printf("%s: the margin is the exact half-gap at %d of the %d points inside the mesh\n",
                t.near_cell ? "neighbour lists" : "tree alone", tight, inside_n);
    EXPECT_GE(tight, 0.99 * inside_n);
  }
}

// Refuses what it cannot search.
TEST(CellLocator, RefusesNoCellsAndNonFiniteCentres) {
  EXPECT_THROW(CellLocator(std::vector<Vec3>{}), std::invalid_argument);
  EXPECT_THROW(CellLocator(std::vector<Vec3>{{0, 0, 0}, {NAN, 0, 0}}), std::invalid_argument);
}
