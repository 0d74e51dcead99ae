// Outlets remove particles and count them; the rest of the system carries on.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double g = 9.81, r = 1e-3;

// A column of 50 spheres 10 mm apart falling freely towards an outlet plane
// z = 0 that takes what passes below it.
Scene falling_column() {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  s.settings.gravity = {0, 0, -g};
  for (int i = 0; i < 50; ++i) s.add_sphere({0, 0, 0.005 + 0.01 * i}, {}, r);
  Outlet o;
  o.kind = OutletKind::plane;
  o.point = {0, 0, 0};
  o.normal = {0, 0, -1};
  s.settings.outlets.push_back(o);
  s.settings.time_step = 1e-4;
  return s;
}

}  // namespace

// Velocity Verlet is exact for free fall, so after n steps the outlet has
// taken exactly the spheres with z0 - g (n dt)^2 / 2 < 0, lowest first, and
// their mass.
TEST(Outlets, PlaneTakesExactlyWhatFellThrough) {
  Scene s = falling_column();
  DemSystem sys = s.make();
  for (long n : {1000L, 2000L, 3000L}) {
    sys.run(n - sys.step_count());
    const double drop = 0.5 * g * std::pow(double(n) * 1e-4, 2);
    long expected = 0;
    for (int i = 0; i < 50; ++i) expected += 0.005 + 0.01 * i - drop < 0.0;
    ASSERT_GT(expected, 0);
    EXPECT_EQ(sys.outlet_totals().count[0], expected) << "after " << n << " steps";
    const double m = s.particles.mass[0];
    EXPECT_NEAR(sys.outlet_totals().mass[0], double(expected) * m, 1e-12 * m * double(expected));
    const HostParticles p = sys.particles_by_id();
    ASSERT_EQ(p.size(), std::size_t(50 - expected));
    EXPECT_EQ(p.id.front(), expected);  // the lowest went first
  }
}

namespace {

Scene pile(bool with_visitor) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.6, 0.5, 0.05));
  s.settings.contact.rolling = RollingModel::elastic_plastic;
  s.settings.gravity = {0, 0, -g};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const double rr = 2e-3, spacing = 4.4e-3;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        s.add_sphere({spacing * (i + 0.5), spacing * (j + 0.5), spacing * (k + 0.5)}, {u(rng), u(rng), u(rng)}, rr);
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    s.walls.push_back(plane({0, 0, 0}, n, 0));
    s.walls.push_back(plane({6 * spacing, 6 * spacing, 0.1}, n, 0));
  }
  if (with_visitor) s.add_sphere({0.013, 0.013, 0.095}, {}, rr);
  Outlet o;
  o.kind = OutletKind::box;
  o.lo = {0, 0, 0.06};
  o.hi = {0.03, 0.03, 0.07};
  s.settings.outlets.push_back(o);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], rr);
  s.settings.skin = 0.4e-3;
  return s;
}

}  // namespace

// Taking a particle out rebuilds the list and drops it from every array
// without disturbing the others: every surviving contact keeps its springs
// exactly, and the pile then moves as the same pile rebuilt without removal
// (to 1e-12 m over 200 steps). The visitor above the pile is later taken by
// the outlet box it falls into.
TEST(Outlets, RemovalLeavesTheRestUndisturbed) {
  DemSystem kept = pile(true).make();
  kept.run(1500);  // the pile has landed; the visitor is still falling
  const std::int64_t visitor = 6 * 6 * 6;
  ASSERT_EQ(kept.particles_by_id().id.back(), visitor);
  DemSystem removed = kept;
  removed.remove_particles({visitor});
  kept.rebuild_neighbor_list();
  const auto before = history_by_ids(kept), after = history_by_ids(removed);
  EXPECT_GT(before.size(), 200u);
  ASSERT_EQ(before.size(), after.size());
  for (const auto& [ids, h] : before) {
    auto it = after.find(ids);
    ASSERT_TRUE(it != after.end());
    EXPECT_EQ(std::memcmp(&h, &it->second, sizeof(ContactHistory)), 0);
  }
  kept.run(200);
  removed.run(200);
  const HostParticles a = kept.particles_by_id(), b = removed.particles_by_id();
  ASSERT_EQ(a.size(), b.size() + 1);
  double worst = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) worst = std::fmax(worst, norm(a.pos[i] - b.pos[i]));
  EXPECT_LT(worst, 1e-12);
  kept.run(3000);
  EXPECT_EQ(kept.outlet_totals().count[0], 1);
  EXPECT_EQ(kept.particles_by_id().size(), b.size());
  // The totals travel with a checkpoint.
  DemSystem copy = pile(true).make();
  copy.restore(kept.save());
  EXPECT_EQ(copy.outlet_totals().count[0], 1);
  EXPECT_DOUBLE_EQ(copy.outlet_totals().mass[0], kept.outlet_totals().mass[0]);
}

namespace {

RunSummary run_quietly(const DemCase& c, const RunOptions& o) {
  std::FILE* quiet = std::fopen("/dev/null", "w");
  const RunSummary r = run_dem_case(c, o, quiet);
  std::fclose(quiet);
  return r;
}

// outlets.csv of one outlet: header, row times, the sum of the per-row
// counts and the last row's total.
struct OutletRows {
  std::string header;
  std::vector<double> times;
  long sum = 0, last_total = -1;
};

OutletRows read_outlet_rows(const std::string& file) {
  OutletRows out;
  std::ifstream csv(file);
  std::getline(csv, out.header);
  for (std::string line; std::getline(csv, line);) {
    double t, mass, total_mass;
    long count;
    EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%ld,%lf,%ld,%lf", &t, &count, &mass, &out.last_total, &total_mass), 5)
        << line;
    out.times.push_back(t);
    out.sum += count;
  }
  return out;
}

}  // namespace

// Through `winnow dem`: outlets.csv has a row per interval whose counts add
// up to the totals.
TEST(Outlets, CsvRowsAddUpToTheTotals) {
  const auto dir = std::filesystem::temp_directory_path() / "winnow_outlet_case";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "case.toml") << R"([simulation]
end_time = 0.3
time_step = 5e-5
[[material]]
name = "m"
young_modulus = 1e7
poisson_ratio = 0.3
density = 2500.0
restitution = 0.5
friction = 0.3
[[particles]]
material = "m"
radius = 0.001
positions = [[0, 0, 0.005], [0, 0, 0.015], [0, 0, 0.025], [0, 0, 0.035], [0, 0, 0.045],
             [0, 0, 0.055], [0, 0, 0.065], [0, 0, 0.075], [0, 0, 0.085], [0, 0, 0.095]]
[[outlet]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, -1]
[output]
interval = 0.05
)";
  const DemCase c = read_dem_case((dir / "case.toml").string());
  RunOptions o;
  o.output_directory = (dir / "out").string();
  const RunSummary r = run_quietly(c, o);
  const OutletRows rows = read_outlet_rows(o.output_directory + "/outlets.csv");
  EXPECT_EQ(rows.header, "time_s,floor_count,floor_mass_kg,floor_total_count,floor_total_mass_kg");
  EXPECT_EQ(rows.times.size(), 6u);  // 0.05 ... 0.3
  // 0.5 g t^2 = 0.441 m at 0.3 s: all ten have fallen through.
  EXPECT_EQ(rows.last_total, 10);
  EXPECT_EQ(rows.sum, 10);
  EXPECT_EQ(r.final_state.particle_contacts, 0);

  // A run that went on past its checkpoint at 0.15 s, restarted from it:
  // the rows after 0.15 s are written once, not twice, and still add up.
  o.output_directory = (dir / "again").string();
  o.end_time = 0.15;
  run_quietly(c, o);
  std::filesystem::copy_file(dir / "again" / "checkpoint.wnc", dir / "at_0.15.wnc",
                             std::filesystem::copy_options::overwrite_existing);
  o.end_time = 0.3;
  o.restart_file = (dir / "at_0.15.wnc").string();
  run_quietly(c, o);  // to 0.3 s
  run_quietly(c, o);  // from 0.15 s again
  const OutletRows again = read_outlet_rows(o.output_directory + "/outlets.csv");
  EXPECT_EQ(again.times, rows.times);
  EXPECT_EQ(again.sum, 10);
  EXPECT_EQ(again.last_total, 10);
}
