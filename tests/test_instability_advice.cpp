// An unstable run names its likely cause (issue 16: absurd gravity or speeds
// were met with "reduce the time step"). The case tells: gravity, or a
// speed, that moves a sphere more than a tenth of the smallest radius in
// one step is named with its key; only without such a cause does the
// message point at the time step against the Rayleigh time. The bundled
// cases have no such cause (the rule must not fire on sound input).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "dem/unstable_state.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/instability_advice.hpp"

namespace fs = std::filesystem;
using namespace winnow;

namespace {

const std::string kSource = WINNOW_SOURCE_DIR;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// cases/settling_bed with `edit` applied (a regex and its replacement), 1 ms long.
DemCase settling_bed_with(const std::string& pattern, const std::string& replacement) {
  std::string text = slurp(kSource + "/cases/settling_bed/case.toml");
  text = std::regex_replace(text, std::regex("end_time = 0\\.6"), "end_time = 0.001");
  const std::string edited = std::regex_replace(text, std::regex(pattern), replacement);
  EXPECT_NE(edited, text) << "the edit " << pattern << " changed nothing";
  const fs::path dir = fs::temp_directory_path() / ("winnow_instability_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "case.toml").string();
  std::ofstream(path) << edited;
  return read_dem_case(path);
}

// What the run says as it stops; "" if it did not stop.
std::string unstable_run(const DemCase& c) {
  RunOptions o;
  o.output_directory = (fs::temp_directory_path() / ("winnow_instability_out_" + std::to_string(::getpid()))).string();
  std::FILE* quiet = std::fopen("/dev/null", "w");
  std::string what;
  try {
    run_dem_case(c, o, quiet);
  } catch (const UnstableStateError& e) {
    what = e.what();
  }
  std::fclose(quiet);
  fs::remove_all(o.output_directory);
  return what;
}

}  // namespace

TEST(InstabilityAdvice, AbsurdGravityIsNamedNotTheTimeStep) {
  const std::string what = unstable_run(settling_bed_with("gravity = \\[0\\.0, 0\\.0, -9\\.81\\]", "gravity = [0.0, 0.0, -1e300]"));
  ASSERT_FALSE(what.empty()) << "gravity of 1e300 m/s^2 did not make the run unstable";
  EXPECT_NE(what.find("[simulation] gravity"), std::string::npos) << what;
  EXPECT_NE(what.find("1e+300 m/s^2"), std::string::npos) << what;
  EXPECT_EQ(what.find("reduce [simulation] time_step"), std::string::npos) << what;
  EXPECT_NE(what.find("no checkpoint of this run was written"), std::string::npos) << what;
}

TEST(InstabilityAdvice, AbsurdInitialVelocityIsNamed) {
  const std::string what = unstable_run(settling_bed_with("seed = 7", "seed = 7\nvelocity = [0.0, 0.0, 1e300]"));
  ASSERT_FALSE(what.empty()) << "spheres at 1e300 m/s did not make the run unstable";
  EXPECT_NE(what.find("[[lattice]] velocity"), std::string::npos) << what;
  EXPECT_NE(what.find("1e+300 m/s"), std::string::npos) << what;
  EXPECT_EQ(what.find("reduce [simulation] time_step"), std::string::npos) << what;
}

// A wall driven at 1e5 m/s would cross 4-mm spheres by 1.8 radii a step at
// the bed's 36 us step: named with its table.
TEST(InstabilityAdvice, FastWallIsNamedWithItsTable) {
  const DemCase c = settling_bed_with("max = \\[0\\.1728, 0\\.1728, 0\\.1\\]",
                                      "max = [0.1728, 0.1728, 0.1]\nvelocity = [1e5, 0.0, 0.0]");
  const std::string cause = instability_cause(c, case_motion(c));
  EXPECT_NE(cause.find("[[wall]] 1 motion"), std::string::npos) << cause;
}

// A coupled run's gas: the server passes the fastest gas the CFD side sent
// (tests/test_link.cpp, Link.UnstableDemIsReportedToTheClient, end to end).
TEST(InstabilityAdvice, FastGasIsNamedInACoupledRun) {
  const DemCase c = read_dem_case(kSource + "/cases/settling_bed/case.toml");
  EXPECT_EQ(instability_cause(c, case_motion(c), 1.0), "");  // 1 m/s moves a sphere 0.02 radii a step
  const std::string cause = instability_cause(c, case_motion(c), 1e9);
  EXPECT_NE(cause.find("gas velocity the CFD side sent"), std::string::npos) << cause;
}

// Without a cause in the case, the time step is what the advice names.
TEST(InstabilityAdvice, SoundCaseAdvisesTheTimeStep) {
  const DemCase c = read_dem_case(kSource + "/cases/settling_bed/case.toml");
  const std::string advice = instability_advice(c, case_motion(c));
  EXPECT_NE(advice.find("reduce [simulation] time_step or rayleigh_fraction"), std::string::npos) << advice;
  EXPECT_NE(advice.find("20% of the Rayleigh time"), std::string::npos) << advice;
}

TEST(InstabilityAdvice, NoBundledCaseHasACause) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kSource + "/cases")) {
    const fs::path file = entry.path() / "case.toml";
    if (!fs::exists(file)) continue;
    DemCase c;
    try {
      c = read_dem_case(file.string());
    } catch (const std::runtime_error& e) {
      // An input the case's own script generates (cases/cyclone's mesh,
      // cases/large_bed's settled bed), absent from a fresh clone: that
      // case's tests build it and run it.
      if (std::string(e.what()).find("No such file or directory") != std::string::npos) continue;
      throw;
    }
    EXPECT_EQ(instability_cause(c, case_motion(c)), "") << file;
    ++checked;
  }
  EXPECT_GE(checked, 5);
}
