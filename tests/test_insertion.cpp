// Insertion: random fills and continuous feeds, without overlaps.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double r = 1e-3;

// Smallest gap between two spheres (negative: an overlap).
double smallest_gap(const HostParticles& p) {
  double gap = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      gap = std::fmin(gap, norm(p.pos[i] - p.pos[j]) - p.radius[i] - p.radius[j]);
  return gap;
}

InsertionSpec feed(double rate) {
  InsertionSpec s;
  s.size = SizeDistribution::fixed(2.0 * r);
  s.density = 2500.0;
  s.lo = {0, 0, 0};
  s.hi = {0.02, 0.02, 0.01};
  s.velocity = {0, 0, -0.5};
  s.rate = rate;
  s.seed = 3;
  return s;
}

Scene fed_scene(double rate) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  s.settings.gravity = {0, 0, -9.81};
  s.settings.insertions.push_back(feed(rate));
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], r);
  s.settings.skin = 0.5e-3;
  return s;
}

}  // namespace

// A feed of 4000 spheres/s into a region they fall out of: the count at
// 0.05/0.1/0.2 s is the rate times the time (within 2%: it is the floor of
// it, counted at the start of the last step).
TEST(Insertion, FeedMatchesTheRate) {
  const double rate = 4000.0;
  DemSystem sys = fed_scene(rate).make();
  for (double t_check : {0.05, 0.1, 0.2}) {
    while (sys.time() < t_check - 0.5 * sys.time_step()) sys.step();
    const double expected = rate * (sys.time() - sys.time_step());
    EXPECT_NEAR(double(sys.inserters()[0].inserted()), expected, 0.02 * expected) << "t = " << sys.time();
    EXPECT_EQ(sys.particles().size(), std::size_t(sys.inserters()[0].inserted()));
  }
}

// Each batch is placed clear of the spheres already there and of itself,
// also when the region is crowded (a 20% fill, then a feed into it). A region
// filled past what random placement can reach (about 38%) takes no more.
TEST(Insertion, PlacesNothingOverlapping) {
  InsertionSpec fill = feed(0.0);
  fill.count = long(0.2 * 0.02 * 0.02 * 0.01 / (4.0 / 3.0 * pi * r * r * r));
  Inserter filler(fill);
  HostParticles all = filler.insert(0.0, HostParticles{}, 0);
  ASSERT_EQ(long(all.size()), fill.count);
  EXPECT_GE(smallest_gap(all), 0.0);
  InsertionSpec more = feed(4000.0);
  more.seed = 4;  // the same seed would replay the fill's candidate spots
  Inserter feeder(more);
  for (double t : {0.01, 0.02}) {  // to about 28% solids: random placement still finds room
    const HostParticles batch = feeder.insert(t, all, std::int64_t(all.size()));
    EXPECT_GT(batch.size(), 0u);
    all.append(batch);
    EXPECT_GE(smallest_gap(all), 0.0) << "t = " << t;
  }
  const HostParticles jammed = feeder.insert(1.0, all, std::int64_t(all.size()));
  EXPECT_LT(jammed.size(), std::size_t(feeder.target(1.0)));
  all.append(jammed);
  EXPECT_GE(smallest_gap(all), 0.0);
  EXPECT_LT(double(all.size()) * 4.0 / 3.0 * pi * r * r * r / (0.02 * 0.02 * 0.01), 0.40);
}

// A mass rate is a particle rate of mass_rate / m.
TEST(Insertion, MassRateFromTheCaseFile) {
  const auto dir = std::filesystem::temp_directory_path() / "winnow_insertion_case";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "case.toml") << R"([simulation]
end_time = 0.1
[[material]]
name = "m"
young_modulus = 1e7
poisson_ratio = 0.3
density = 2500.0
restitution = 0.5
friction = 0.3
[[insertion]]
material = "m"
diameter = 0.002
min = [0.0, 0.0, 0.0]
max = [0.02, 0.02, 0.01]
velocity = [0.0, 0.0, -0.5]
mass_rate = 0.01
[[insertion]]
material = "m"
diameter = 0.002
min = [0.1, 0.0, 0.0]
max = [0.12, 0.02, 0.02]
solid_fraction = 0.2
)";
  const DemCase c = read_dem_case((dir / "case.toml").string());
  ASSERT_EQ(c.settings.insertions.size(), 2u);
  const double m = 2500.0 * 4.0 / 3.0 * pi * 1e-9;
  EXPECT_NEAR(c.settings.insertions[0].rate, 0.01 / m, 1e-9 / m);
  EXPECT_EQ(c.settings.insertions[1].count, std::llround(0.2 * 0.02 * 0.02 * 0.02 / (4.0 / 3.0 * pi * 1e-9)));
  DemSystem sys(c.particles, c.walls, c.materials, c.overrides, c.settings);
  // The fill is there from t = 0, without overlaps.
  EXPECT_EQ(long(sys.particles().size()), c.settings.insertions[1].count);
  EXPECT_GT(smallest_gap(sys.particles().download()), 0.0);
}

// Two [[insertion]] tables into the same region at the same time: the
// second places its spheres clear of the first's, placed in the same call
// (DemSystem hands each inserter the spheres the ones before it added).
// The two share a seed, so the second's first candidate spots are the
// first's spheres exactly: without the hand-over they would coincide.
TEST(Insertion, LaterTablesAvoidWhatEarlierTablesPlacedInTheSameStep) {
  Scene s = fed_scene(0.0);
  InsertionSpec fill = feed(0.0);
  fill.count = long(0.05 * 0.02 * 0.02 * 0.01 / (4.0 / 3.0 * pi * r * r * r));  // 5 % solids each
  s.settings.insertions = {fill, fill};
  DemSystem sys = s.make();
  const HostParticles all = sys.particles().download();
  ASSERT_EQ(long(all.size()), 2 * fill.count);
  EXPECT_GE(smallest_gap(all), 0.0);
}

// A run with a feed, stopped and restarted from a checkpoint, inserts the
// same spheres at the same places (the generator state travels) and ends
// bit-identical.
TEST(Insertion, RestartContinuesTheFeedBitIdentical) {
  const Scene s = fed_scene(4000.0);
  DemSystem straight = s.make();
  straight.run(1200);
  DemSystem first = s.make();
  first.run(500);
  const std::string path = (std::filesystem::temp_directory_path() / "winnow_insertion.wnc").string();
  write_checkpoint(path, first.save());
  DemSystem second = s.make();
  second.restore(read_checkpoint(path));
  second.run(700);
  const HostParticles a = straight.particles_by_id(), b = second.particles_by_id();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(std::memcmp(&a.pos[i], &b.pos[i], sizeof(Vec3)), 0) << "particle " << a.id[i];
    ASSERT_EQ(std::memcmp(&a.vel[i], &b.vel[i], sizeof(Vec3)), 0) << "particle " << a.id[i];
  }
}

namespace {

// Smallest gap between a sphere of `batch` and one of `others` or another of `batch`.
double smallest_gap_to(const HostParticles& batch, const HostParticles& others) {
  double gap = smallest_gap(batch);
  for (std::size_t i = 0; i < batch.size(); ++i)
    for (std::size_t j = 0; j < others.size(); ++j)
      gap = std::fmin(gap, norm(batch.pos[i] - others.pos[j]) - batch.radius[i] - others.radius[j]);
  return gap;
}

double total_mass(const HostParticles& p) {
  double m = 0.0;
  for (double x : p.mass) m += x;
  return m;
}

}  // namespace

// A fill of 2000 spheres of 1 and 2 mm, 70/30 by number (about 10% solids):
// no overlaps, only the listed sizes, centres at least the largest radius
// inside the region, and the number fraction of 1 mm spheres within 5
// standard errors (5 sqrt(0.7 0.3 / 2000) = 0.051) of 0.7.
TEST(Insertion, BimodalFillHasTheListedSizes) {
  InsertionSpec s;
  s.size = SizeDistribution::discrete({1e-3, 2e-3}, {0.7, 0.3}, SizeBasis::number);
  s.density = 2500.0;
  s.lo = {0, 0, 0};
  s.hi = {0.04, 0.04, 0.02};
  s.count = 2000;
  s.seed = 5;
  Inserter ins(s);
  const HostParticles p = ins.insert(0.0, HostParticles{}, 0);
  ASSERT_EQ(p.size(), 2000u);
  EXPECT_GE(smallest_gap(p), 0.0);
  long small = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p.radius[i] == 0.5e-3 || p.radius[i] == 1e-3) << p.radius[i];
    small += p.radius[i] == 0.5e-3;
    const Vec3 x = p.pos[i];
    ASSERT_TRUE(x.x >= 1e-3 && x.x <= 0.039 && x.y >= 1e-3 && x.y <= 0.039 && x.z >= 1e-3 && x.z <= 0.019);
  }
  EXPECT_NEAR(double(small) / 2000.0, 0.7, 5.0 * std::sqrt(0.7 * 0.3 / 2000.0));
  EXPECT_DOUBLE_EQ(ins.inserted_mass(), total_mass(p));
}

// A mass feed of log-normal spheres (d50 = 1 mm by mass, sigma_g = 1.3,
// 0.5 to 2 mm) at 8 g/s, about 8400 spheres per second, falling out of the
// region: the inserted mass is the request within 2% at 0.1, 0.15 and
// 0.2 s (about 780 spheres at the first). The feed meters mass, so it is in
// fact never more than the request and never short of it by a whole
// largest sphere (0.0105 g, 1.3% of the request at 0.1 s).
TEST(Insertion, LogNormalMassFeedMatchesTheMassRate) {
  Scene scene = fed_scene(0.0);
  InsertionSpec& s = scene.settings.insertions[0];
  s.size = SizeDistribution::lognormal(1e-3, 1.3, 0.5e-3, 2e-3, SizeBasis::mass);
  s.mass_rate = 0.008;
  DemSystem sys = scene.make();
  const double largest = sphere_mass(2500.0, 1e-3);
  for (double t_check : {0.1, 0.15, 0.2}) {
    while (sys.time() < t_check - 0.5 * sys.time_step()) sys.step();
    const double expected = s.mass_rate * (sys.time() - sys.time_step());  // inserted at the last step's start
    const double inserted = sys.inserters()[0].inserted_mass();
    EXPECT_NEAR(inserted, expected, 0.02 * expected) << "t = " << sys.time();
    EXPECT_LE(inserted, expected * (1.0 + 1e-12));
    EXPECT_GT(inserted, expected - largest);
    const HostParticles p = sys.particles().download();
    EXPECT_NEAR(total_mass(p), inserted, 1e-12 * inserted);
    EXPECT_EQ(long(p.size()), sys.inserters()[0].inserted());
  }
  EXPECT_GT(sys.inserters()[0].inserted(), 1000);
}

// A feed through a tilted 20 x 16 mm face (normal (1, 0, -1) / sqrt 2) of
// 1 and 2 mm spheres, 60/40 by number, at 30 g/s (about 6000 spheres per
// second, 6% solids in the stream), moved on kinematically at the feed
// velocity between calls 0.1 ms apart. Every new sphere lies on the face's
// rectangle (projected, at least the largest radius inside its edges), one
// of its radii downstream of it (so within one largest diameter), overlaps
// no other (brute force), and has the feed velocity; the inserted mass is
// the request within 2% at 0.1, 0.2 and 0.3 s, with nothing left owed.
TEST(Insertion, FaceFeedEntersThroughTheFace) {
  InsertionSpec s;
  s.size = SizeDistribution::discrete({1e-3, 2e-3}, {0.6, 0.4}, SizeBasis::number);
  s.density = 2500.0;
  InsertionFace f;
  f.center = {0.01, -0.02, 0.05};
  f.normal = (1.0 / std::sqrt(2.0)) * Vec3{1, 0, -1};
  f.axis_u = {0, 1, 0};
  f.half_u = 0.01;
  f.half_v = 0.008;
  s.face = f;
  s.velocity = {0.3, 0.1, -0.6};
  s.mass_rate = 0.03;
  s.seed = 8;
  Inserter ins(s);
  const Vec3 axis_v = cross(f.normal, f.axis_u);
  const double dt = 1e-4, r_max = 1e-3;
  HostParticles all;
  long step = 0;
  for (double t_check : {0.1, 0.2, 0.3}) {
    for (; double(step) * dt < t_check - 0.5 * dt; ++step) {
      const double t = double(step) * dt;
      const HostParticles batch = ins.insert(t, all, std::int64_t(all.size()));
      for (std::size_t k = 0; k < batch.size(); ++k) {
        const Vec3 rel = batch.pos[k] - f.center;
        const double r = batch.radius[k];
        ASSERT_LE(std::fabs(dot(rel, f.axis_u)), f.half_u - r_max);
        ASSERT_LE(std::fabs(dot(rel, axis_v)), f.half_v - r_max);
        ASSERT_GT(dot(rel, f.normal), r);
        ASSERT_LE(dot(rel, f.normal), std::fmin(2.0 * r_max, r * (1.0 + 1e-5)));
        ASSERT_EQ(std::memcmp(&batch.vel[k], &s.velocity, sizeof(Vec3)), 0);
      }
      ASSERT_GE(smallest_gap_to(batch, all), 0.0) << "t = " << t;
      all.append(batch);
      for (std::size_t i = 0; i < all.size(); ++i) all.pos[i] += dt * all.vel[i];
    }
    const double t_last = double(step - 1) * dt, expected = s.mass_rate * t_last;
    EXPECT_NEAR(ins.inserted_mass(), expected, 0.02 * expected) << "t = " << t_last;
    EXPECT_FALSE(ins.due(t_last));
  }
  EXPECT_GT(all.size(), 1500u);
}

// A face in the plane of a wall (an inlet in a lid): the spheres, one radius
// and a hair below it, do not count as touching it, so a DEM run feeds at
// the rate (3000 log-normal spheres per second, within 2% at 0.1 s), all
// below the lid, without overlaps.
TEST(Insertion, FaceInAWallPlaneFeeds) {
  Scene scene = fed_scene(3000.0);
  InsertionSpec& s = scene.settings.insertions[0];
  s.size = SizeDistribution::lognormal(1e-3, 1.3, 0.5e-3, 2e-3, SizeBasis::number);
  InsertionFace f;
  f.center = {0.0, 0.0, 0.05};
  f.normal = {0, 0, -1};
  f.axis_u = {1, 0, 0};
  f.half_u = f.half_v = 0.01;
  s.face = f;
  scene.walls.push_back(plane({0, 0, 0.05}, {0, 0, 1}, 0));
  DemSystem sys = scene.make();
  while (sys.time() < 0.1 - 0.5 * sys.time_step()) sys.step();
  const double expected = 3000.0 * (sys.time() - sys.time_step());
  EXPECT_NEAR(double(sys.inserters()[0].inserted()), expected, 0.02 * expected);
  const HostParticles p = sys.particles().download();
  EXPECT_EQ(long(p.size()), sys.inserters()[0].inserted());
  EXPECT_GE(smallest_gap(p), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_LT(p.pos[i].z + p.radius[i], 0.05);
}

// A log-normal mass feed restarted from a checkpoint continues bit for bit:
// the generator, the mass so far and the size drawn for the next sphere
// all travel.
TEST(Insertion, RestartWithASizeDistributionIsBitIdentical) {
  Scene s = fed_scene(0.0);
  s.settings.insertions[0].size = SizeDistribution::lognormal(1e-3, 1.3, 0.5e-3, 2e-3, SizeBasis::mass);
  s.settings.insertions[0].mass_rate = 0.004;
  DemSystem straight = s.make();
  straight.run(1200);
  DemSystem first = s.make();
  first.run(500);
  const std::string path = (std::filesystem::temp_directory_path() / "winnow_insertion_sizes.wnc").string();
  write_checkpoint(path, first.save());
  DemSystem second = s.make();
  second.restore(read_checkpoint(path));
  second.run(700);
  const HostParticles a = straight.particles_by_id(), b = second.particles_by_id();
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.radius[i], b.radius[i]) << "particle " << a.id[i];
    ASSERT_EQ(std::memcmp(&a.pos[i], &b.pos[i], sizeof(Vec3)), 0) << "particle " << a.id[i];
  }
  EXPECT_EQ(straight.inserters()[0].inserted_mass(), second.inserters()[0].inserted_mass());
}

// A fill of an annular cylinder on an inclined axis (the pour around a pipe
// that boxes could only tile): 600 spheres of 1 mm in R 10 mm, r 4 mm, L 50
// mm along (1, 1, 1). Every sphere lies inside (axially in [m, L - m],
// radially in [r + m, R - m], m the radius, to 1e-12 m of rounding), none
// overlaps, and the centres are uniform in the volume: the fraction with
// rho^2 below the middle of its range and the fraction in the axial lower
// half are each 1/2 within 4 standard errors (sqrt(1/4 / 600) = 0.020;
// the fill's 1.6 % solids biases neither measurably).
TEST(Insertion, CylinderFillIsUniformInsideTheAnnulus) {
  InsertionSpec s;
  s.size = SizeDistribution::fixed(2.0 * r);
  s.density = 2500.0;
  InsertionCylinder c;
  c.base = {0.01, -0.02, 0.1};
  c.axis = {1.0, 1.0, 1.0};
  c.length = 0.05;
  c.radius = 0.01;
  c.inner_radius = 0.004;
  s.cylinder = c;
  s.count = 600;
  s.seed = 5;
  Inserter ins(s);
  const HostParticles p = ins.insert(0.0, HostParticles{}, 0);
  ASSERT_EQ(p.size(), 600u);
  EXPECT_GE(smallest_gap(p), 0.0);
  const Vec3 axis = (1.0 / std::sqrt(3.0)) * Vec3{1.0, 1.0, 1.0};
  const double a = c.inner_radius + r, b = c.radius - r;
  int inner_half = 0, lower_half = 0;
  for (const Vec3& x : p.pos) {
    const double t = dot(x - c.base, axis);
    const double rho2 = norm2(x - c.base - t * axis);
    ASSERT_GE(t, r - 1e-12);
    ASSERT_LE(t, c.length - r + 1e-12);
    ASSERT_GE(std::sqrt(rho2), a - 1e-12);
    ASSERT_LE(std::sqrt(rho2), b + 1e-12);
    inner_half += rho2 < 0.5 * (a * a + b * b);
    lower_half += t < 0.5 * c.length;
  }
  EXPECT_NEAR(inner_half / 600.0, 0.5, 4.0 * 0.0204);
  EXPECT_NEAR(lower_half / 600.0, 0.5, 4.0 * 0.0204);
  // And a solid cylinder (no core) reaches its axis.
  s.cylinder->inner_radius = 0.0;
  Inserter solid(s);
  const HostParticles q = solid.insert(0.0, HostParticles{}, 0);
  double closest = 1e300;
  for (const Vec3& x : q.pos) {
    const double t = dot(x - c.base, axis);
    closest = std::fmin(closest, norm(x - c.base - t * axis));
  }
  EXPECT_LT(closest, 0.002);  // about 0.4 mm expected for 600 centres uniform in the disc
}

// A batch feed (a pour of N spheres every interval, in one table): 40 at
// start = 5 ms and 40 more every 10 ms until end = 32 ms, so 40 are owed
// from 5 ms, 80 from 15 ms, 120 from 25 ms and no more after (the batch
// times 35 ms on lie past the end); each call places exactly what is owed,
// without overlaps.
TEST(Insertion, BatchFeedPlacesNEveryInterval) {
  InsertionSpec s = feed(0.0);
  s.batch = 40;
  s.interval = 0.01;
  s.start = 0.005;
  s.end = 0.032;
  Inserter ins(s);
  const double times[] = {0.004, 0.005, 0.0149, 0.015, 0.025, 0.0351, 1.0};
  const long owed[] = {0, 40, 40, 80, 120, 120, 120};
  HostParticles all;
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(ins.target(times[k]), owed[k]) << "t = " << times[k];
    all.append(ins.insert(times[k], all, std::int64_t(all.size())));
    EXPECT_EQ(long(all.size()), owed[k]) << "t = " << times[k];
  }
  EXPECT_GE(smallest_gap(all), 0.0);
  s.interval = 0.0;
  EXPECT_THROW({ Inserter bad(s); }, std::invalid_argument);
}
