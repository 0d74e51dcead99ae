// Insertion: random fills and continuous feeds, without overlaps.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "dem_test_support.hpp"
#include "dem/time_step.hpp"
#include "io/case_file.hpp"
#include "io/checkpoint.hpp"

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
  s.radius = r;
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
