// The walls' load (DemSystem::keep_wall_load, wall_load.csv): the impulse
// the walls and meshes exert on the particles, against the momentum it
// must account for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

Vec3 total_force(const HostParticles& p) {
  Vec3 f;
  for (const Vec3& fi : p.force) f += fi;
  return f;
}

double total_mass(const HostParticles& p) {
  double m = 0.0;
  for (double mi : p.mass) m += mi;
  return m;
}

}  // namespace

// Velocity Verlet gives P(T) - P(0) = dt sum_{k=1..N} F_k - dt/2 (F_N - F_0)
// for the total force F_k at the end of step k (each step's second half kick
// takes F_k, the next step's first one too). Pair forces cancel in pairs,
// gravity is N dt M g, so the walls' impulse (sum of their F_k dt) must be
// P(T) - P(0) + dt/2 (F_N - F_0) - N dt M g. 64 frictional spheres with
// rolling springs falling into a box of six planes, bouncing off the floor
// and the side walls and off each other, 3,000 steps: a momentum identity of
// the integrator, so it holds to round-off (sums of ~10^5 terms of the
// order of the weight: 1e-9 of the gravity impulse leaves a factor 1e4).
TEST(WallLoad, WallImpulseIsWhatTheMomentumAndGravityLeave) {
  Scene s = lattice_in_a_box(4, 7, 0.03);
  DemSystem sys = s.make();
  sys.run(500);  // under way: falling, the first spheres on the floor
  sys.keep_wall_load(true);
  const HostParticles a = sys.particles_by_id();
  const long steps = 3000;
  sys.run(steps);
  const HostParticles b = sys.particles_by_id();
  const double dt = sys.time_step(), m = total_mass(a);
  const Vec3 expected = (momentum(b).total - momentum(a).total) + 0.5 * dt * (total_force(b) - total_force(a)) -
                        (double(steps) * dt * m) * s.settings.gravity;
  const Vec3 got = sys.wall_impulse();
  const double scale = double(steps) * dt * m * 9.81;
  std::printf("  wall impulse (%.6e, %.6e, %.6e) N s, from the momentum (%.6e, %.6e, %.6e); gravity's %.6e\n", got.x,
              got.y, got.z, expected.x, expected.y, expected.z, scale);
  EXPECT_GT(got.z, 0.5 * scale);  // the floor carried the bed for a good part of the window
  EXPECT_GT(std::fabs(got.x) + std::fabs(got.y), 1e-6 * scale);  // and the side walls were hit
  EXPECT_LT(norm(got - expected), 1e-9 * scale);
}

// Not kept: no impulse, and the run is the same bits as one that keeps it
// (the load is taken as the difference the walls make to each force, so
// keeping it cannot change the rounding of the run).
TEST(WallLoad, KeepingTheLoadChangesNothingInTheRun) {
  const Scene s = lattice_in_a_box(3, 11, 0.02);
  DemSystem kept = s.make(), plain = s.make();
  kept.keep_wall_load(true);
  kept.run(1500);
  plain.run(1500);
  EXPECT_TRUE(same_particle_bits(kept.particles_by_id(), plain.particles_by_id()));
  EXPECT_EQ(norm(plain.wall_impulse()), 0.0);
  EXPECT_GT(kept.wall_impulse().z, 0.0);
}

// Through `winnow dem`: wall_load.csv has a row per [output]
// wall_load_interval, each the mean force over its interval. Nine spheres
// dropped 0.5 mm onto a floor come to rest within 0.1 s (restitution 0.3);
// then the floor carries their weight: the last rows' mean vertical force
// is N m g to 1e-3 (what is left of their bouncing after 0.2 s is far
// below that), the horizontal ones zero (they rest on a flat floor).
TEST(WallLoad, CsvRowsGiveTheRestingSpheresWeight) {
  const auto dir = std::filesystem::temp_directory_path() / "winnow_wall_load_case";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "case.toml") << R"([simulation]
end_time = 0.3
time_step = 2e-5
gravity = [0.0, 0.0, -9.81]
[[material]]
name = "m"
young_modulus = 1e7
poisson_ratio = 0.3
density = 2500.0
restitution = 0.3
friction = 0.3
[[wall]]
type = "plane"
material = "m"
point = [0, 0, 0]
normal = [0, 0, 1]
[[particles]]
material = "m"
radius = 0.001
positions = [[0, 0, 0.0015], [0.003, 0, 0.0015], [0.006, 0, 0.0015], [0, 0.003, 0.0015], [0.003, 0.003, 0.0015],
             [0.006, 0.003, 0.0015], [0, 0.006, 0.0015], [0.003, 0.006, 0.0015], [0.006, 0.006, 0.0015]]
[output]
interval = 0.1
wall_load_interval = 0.05
)";
  const DemCase c = read_dem_case((dir / "case.toml").string());
  RunOptions o;
  o.output_directory = (dir / "out").string();
  std::FILE* quiet = std::fopen("/dev/null", "w");
  run_dem_case(c, o, quiet);
  std::fclose(quiet);
  std::ifstream csv(dir / "out" / "wall_load.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "time_s,mean_force_x_N,mean_force_y_N,mean_force_z_N");
  std::vector<double> times;
  std::vector<Vec3> force;
  for (std::string line; std::getline(csv, line);) {
    double t;
    Vec3 f;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &f.x, &f.y, &f.z), 4) << line;
    times.push_back(t);
    force.push_back(f);
  }
  ASSERT_EQ(times.size(), 6u);  // 0.05 ... 0.3
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_NEAR(times[k], 0.05 * double(k + 1), 1e-9);
  const double weight = 9 * sphere_mass(2500.0, 0.001) * 9.81;
  for (std::size_t k = 4; k < 6; ++k) {
    std::printf("  %.2f s: mean wall force (%.3e, %.3e, %.6e) N, weight %.6e N\n", times[k], force[k].x, force[k].y,
                force[k].z, weight);
    EXPECT_NEAR(force[k].z, weight, 1e-3 * weight);
    EXPECT_LT(std::fabs(force[k].x) + std::fabs(force[k].y), 1e-6 * weight);
  }
}
