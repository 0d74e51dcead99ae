// Conservation laws and run-to-run reproducibility of the DEM step.
#include <gtest/gtest.h>

#include <cstdio>
#include <omp.h>
#include <cstring>
#include <random>
#include <map>
#include <set>

#include "dem_test_support.hpp"
#include "dem/time_step.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

// n^3 spheres of radius r on a lattice with random velocities in [-v, v]^3.
void random_gas(Scene& s, int n, double r, double spacing, double v, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-v, v);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        s.add_sphere({spacing * (i + 0.5), spacing * (j + 0.5), spacing * (k + 0.5)}, {u(rng), u(rng), u(rng)}, r);
}

void add_box(Scene& s, Vec3 lo, Vec3 hi, int material) {
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane(lo, n, material));
    s.walls.push_back(plane(hi, n, material));
  }
}

}  // namespace

// e = 1, mu = 0: 27 spheres (R 2 mm, E 1e7 Pa, up to 1 m/s) colliding with
// each other and six walls for 1e5 steps. Velocity Verlet is symplectic, so
// energy is not lost or gained on average, but each Hertz collision leaves an
// error of order (dt/t_c)^2.5 (measured: 1e-4 at 20 steps per contact, 1e-6
// at 320), because the force switches on non-smoothly. To reach 1e-6 after
// hundreds of collisions the contacts are resolved with dt = 0.01 T_R (about
// 230 steps per contact). Kinetic + Hertz elastic energy, sampled every 5
// steps whenever no contact is active, stays within 1e-6 of its initial value;
// samples taken mid-contact carry the integrator's bounded O(dt^2) shadow-
// energy oscillation and stay within 1e-4.
TEST(Conservation, ElasticBoxConservesEnergyTo1e6Over1e5Steps) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 1.0, 0.0));
  const double r = 2e-3, spacing = 6e-3;
  random_gas(s, 3, r, spacing, 1.0, 42);
  add_box(s, {0, 0, 0}, {3 * spacing, 3 * spacing, 3 * spacing}, 0);
  s.settings.time_step = 0.01 * rayleigh_time(s.materials[0], r);
  DemSystem sys = s.make();
  const Diagnostics d0 = sys.diagnostics();
  const double e0 = d0.kinetic_energy + d0.elastic_energy;
  double worst_free = 0.0, worst_contact = 0.0;
  long free_samples = 0, contact_samples = 0;
  for (int block = 0; block < 20000; ++block) {
    sys.run(5);
    const Diagnostics d = sys.diagnostics();
    const double err = std::fabs(d.kinetic_energy + d.elastic_energy - e0) / e0;
    if (d.particle_contacts + d.wall_contacts == 0) {
      worst_free = std::fmax(worst_free, err);
      ++free_samples;
    } else {
      worst_contact = std::fmax(worst_contact, err);
      ++contact_samples;
    }
  }
  std::printf("  1e5 steps: worst relative energy error %.2e between contacts (%ld samples), %.2e mid-contact (%ld samples)\n",
              worst_free, free_samples, worst_contact, contact_samples);
  EXPECT_EQ(sys.step_count(), 100000);
  EXPECT_GT(contact_samples, 50);  // the gas really collided, many times
  EXPECT_GT(free_samples, 100);
  EXPECT_LT(worst_free, 1e-6);
  EXPECT_LT(worst_contact, 1e-4);
}

// Pair forces are stored once and applied with opposite signs, so total
// linear momentum of a frictional, damped cloud without walls or gravity is
// conserved to round-off.
TEST(Conservation, LinearMomentumConservedToRoundOff) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.4, 0.1));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  random_gas(s, 6, 2e-3, 4.5e-3, 0.5, 7);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], 2e-3);
  DemSystem sys = s.make();
  const Momentum before = momentum(sys.particles_by_id());
  long contacts = 0;
  for (int k = 0; k < 30; ++k) {
    sys.run(100);
    contacts += sys.diagnostics().particle_contacts;
  }
  EXPECT_GT(contacts, 20);  // contacts seen at the 30 samples: the cloud really collided
  const Momentum after = momentum(sys.particles_by_id());
  EXPECT_LT(norm(after.total - before.total), 1e-12 * before.scale);
}

namespace {

// 8x8x8 frictional spheres poured onto a floor in a box.
Scene frictional_pile(double skin) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.6, 0.5, 0.05));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  s.settings.gravity = {0, 0, -9.81};
  const double r = 2e-3, spacing = 4.4e-3;
  random_gas(s, 8, r, spacing, 0.05, 3);
  add_box(s, {0, 0, 0}, {8 * spacing, 8 * spacing, 0.1}, 0);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], r);
  s.settings.skin = skin;
  return s;
}

double max_position_difference(const HostParticles& a, const HostParticles& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::fmax(worst, norm(a.pos[i] - b.pos[i]));
  return worst;
}

}  // namespace

// Contact history moves with the pair (matched by its indices before the
// sort) when the list is rebuilt and the particles re-sorted: after a pile
// has flowed with a wide skin (so particles changed bins and the rebuild reorders them), every
// touching pair has exactly the same springs after the rebuild as before.
TEST(NeighborList, HistoryCarriedAcrossRebuildsPairByPair) {
  Scene s = frictional_pile(2.0e-3);
  DemSystem sys = s.make();
  sys.run(1500);
  const std::vector<std::int64_t> order_before = sys.particles().id.to_host();
  const auto before = history_by_ids(sys);
  sys.rebuild_neighbor_list();
  const std::vector<std::int64_t> order_after = sys.particles().id.to_host();
  const auto after = history_by_ids(sys);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < order_before.size(); ++i) moved += order_before[i] != order_after[i];
  EXPECT_GT(moved, 50u) << "the rebuild should have re-sorted particles";
  EXPECT_GT(before.size(), 300u);
  ASSERT_EQ(before.size(), after.size());
  for (const auto& [ids, h] : before) {
    auto it = after.find(ids);
    ASSERT_TRUE(it != after.end()) << "pair " << ids.first << "-" << ids.second << " lost its history";
    EXPECT_EQ(std::memcmp(&h, &it->second, sizeof(ContactHistory)), 0);
  }
}

// The trajectory does not depend on when the list is rebuilt: a pile rebuilt
// every step and the same pile rebuilt by the half-skin criterion stay
// together to 1e-12 m over 100 steps (summation order differs, nothing else).
TEST(NeighborList, RebuildingEveryStepDoesNotChangeTheTrajectory) {
  Scene s = frictional_pile(0.4e-3);
  DemSystem ordinary = s.make();
  ordinary.run(1500);
  DemSystem every_step = ordinary;
  for (int k = 0; k < 100; ++k) {
    ordinary.step();
    every_step.step();
    every_step.rebuild_neighbor_list();
  }
  EXPECT_GT(ordinary.diagnostics().particle_contacts, 300);
  EXPECT_LT(max_position_difference(ordinary.particles_by_id(), every_step.particles_by_id()), 1e-12);
}

// Every pair within r_i + r_j + skin is in the list exactly once (checked
// against all N^2 pairs), for a polydisperse random cloud.
TEST(NeighborList, MatchesBruteForce) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.3));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.0, 0.05), rad(1e-3, 2e-3);
  for (int i = 0; i < 1500; ++i) s.add_sphere({pos(rng), pos(rng), pos(rng)}, {}, rad(rng));
  s.settings.time_step = 1e-6;
  s.settings.skin = 0.5e-3;
  DemSystem sys = s.make();
  const HostParticles p = sys.particles().download();  // sorted order, as the list indexes it
  const std::vector<int> rows = sys.neighbors().row_start.to_host();
  const std::vector<int> partner = sys.neighbors().partner.to_host();
  std::set<std::pair<std::int64_t, std::int64_t>> listed;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = rows[i]; k < rows[i + 1]; ++k) {
      const std::int64_t a = p.id[i], b = p.id[std::size_t(partner[std::size_t(k)])];
      EXPECT_TRUE(listed.insert({std::min(a, b), std::max(a, b)}).second) << "pair listed twice";
    }
  std::size_t expected = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cut = p.radius[i] + p.radius[j] + 0.5e-3;
      if (norm2(p.pos[i] - p.pos[j]) >= cut * cut) continue;
      ++expected;
      EXPECT_TRUE(listed.count({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])})) << "pair missing";
    }
  EXPECT_GT(expected, 1000u);
  EXPECT_EQ(listed.size(), expected);
}

// The same run on 1 and 2 OpenMP threads gives bit-identical states.
TEST(Reproducibility, OneAndTwoThreadsGiveIdenticalResults) {
  const int saved = omp_get_max_threads();
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    Scene s = frictional_pile(0.4e-3);
    DemSystem sys = s.make();
    sys.run(1500);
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
