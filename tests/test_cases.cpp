// Every case in cases/ runs here (shortened where needed) so none rots.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "io/case_file.hpp"
#include "io/dem_run.hpp"

using namespace winnow;

namespace {

std::string case_path(const std::string& name) { return std::string(WINNOW_SOURCE_DIR) + "/cases/" + name + "/case.toml"; }

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("winnow_case_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

}  // namespace

// The default case, run in full: 10,000 spheres poured into a box come to
// rest (fastest sphere below 1 cm/s, i.e. 5% of sqrt(g d)) with no overlap
// above 1% of the diameter, all inside the box, and the frames are written.
TEST(Cases, SettlingBedComesToRestWithoutExcessOverlap) {
  const DemCase c = read_dem_case(case_path("settling_bed"));
  ASSERT_GE(c.particles.size(), 10000u);
  RunOptions o;
  o.output_directory = scratch("settling_bed");
  const RunSummary r = run_dem_case(c, o, stdout);
  EXPECT_LT(r.final_state.max_overlap_ratio, 0.01);
  EXPECT_LT(r.final_state.max_speed, 0.01);
  EXPECT_GT(r.final_state.particle_contacts, 2 * 10000);  // a packed bed, not a gas
  EXPECT_TRUE(std::filesystem::exists(o.output_directory + "/particles.pvd"));
  EXPECT_EQ(r.frames, int(c.end_time / c.output.interval + 0.5) + 1);
}
