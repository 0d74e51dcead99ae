// `winnow run CASE --restart DIR` (issue 16): a coupled run stopped after
// CFD step k and resumed from the checkpoints both sides wrote there ends
// bit for bit where the run that never stopped ends — the built-in solver
// (its BDF2 levels included) and the DEM (its contacts and the fluid forces
// of its last step) are both deterministic on the CPU build, so nothing less
// than identical bits is accepted. The default case (cases/bubbling_bed),
// 20 CFD steps of 0.2 ms straight, and 10 + 10 with a restart between (the
// first part's closing frame at the restart time is dropped from the series
// and the resumed run's closing frame takes its number, so both series end
// alike).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "drivers/coupled_run.hpp"
#include "formats/checkpoint.hpp"
#include "formats/fluid_checkpoint.hpp"

namespace fs = std::filesystem;
using namespace winnow;

namespace {

const std::string kCase = std::string(WINNOW_SOURCE_DIR) + "/cases/bubbling_bed/case.toml";

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

CoupledRunSummary run(const fs::path& dir, double end_time, const std::string& restart = "") {
  CoupledRunOptions o;
  o.output_directory = dir.string();
  o.end_time = end_time;
  o.winnow_binary = WINNOW_BINARY;
  o.plots = false;
  o.restart_directory = restart;
  std::FILE* log = std::tmpfile();
  const CoupledRunSummary r = run_coupled_case(kCase, o, log);
  std::fclose(log);
  return r;
}

// What a refused restart says.
std::string restart_error(const fs::path& dir, double end_time, const std::string& restart) {
  try {
    run(dir, end_time, restart);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class CoupledRestart : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("winnow_restart_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    straight_ = run(root_ / "straight", 0.004);
    first_ = run(root_ / "resumed", 0.002);
    // The DEM side's checkpoint of step 10, for the refusal of mixed steps.
    fs::create_directories(root_ / "early");
    fs::copy_file(root_ / "resumed" / "checkpoint.wnc", root_ / "early" / "checkpoint.wnc");
    resumed_ = run(root_ / "resumed", 0.004, (root_ / "resumed").string());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static CoupledRunSummary straight_, first_, resumed_;
};

fs::path CoupledRestart::root_;
CoupledRunSummary CoupledRestart::straight_, CoupledRestart::first_, CoupledRestart::resumed_;

}  // namespace

TEST_F(CoupledRestart, ResumedRunTakesTheRemainingSteps) {
  EXPECT_EQ(straight_.cfd_steps, 20);
  EXPECT_EQ(first_.cfd_steps, 10);
  EXPECT_EQ(resumed_.first_step, 11);
  EXPECT_EQ(resumed_.cfd_steps, 10);
  EXPECT_EQ(resumed_.sim_time, straight_.sim_time);
  EXPECT_EQ(resumed_.server_status, 0);
}

TEST_F(CoupledRestart, FluidEndsBitForBit) {
  const FluidCheckpoint a = read_fluid_checkpoint((root_ / "straight" / fluid_checkpoint_name).string());
  const FluidCheckpoint b = read_fluid_checkpoint((root_ / "resumed" / fluid_checkpoint_name).string());
  EXPECT_EQ(a.step, 20);
  EXPECT_EQ(b.step, 20);
  EXPECT_EQ(a.flow.time, b.flow.time);
  EXPECT_TRUE(same_bits(a.flow.pressure, b.flow.pressure));
  EXPECT_TRUE(same_bits(a.flow.eps, b.flow.eps));
  EXPECT_TRUE(same_bits(a.flow.eps_old2, b.flow.eps_old2));
  EXPECT_TRUE(same_bits(a.flow.source, b.flow.source));
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(same_bits(a.flow.u[d], b.flow.u[d])) << "velocity component " << d;
    EXPECT_TRUE(same_bits(a.flow.u_old2[d], b.flow.u_old2[d])) << "BDF2 level n - 1, component " << d;
  }
}

TEST_F(CoupledRestart, ParticlesEndBitForBit) {
  const DemState a = read_checkpoint((root_ / "straight" / "checkpoint.wnc").string());
  const DemState b = read_checkpoint((root_ / "resumed" / "checkpoint.wnc").string());
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.steps, b.steps);
  ASSERT_EQ(a.particles.size(), 9240u);
  EXPECT_TRUE(same_bits(a.particles.pos, b.particles.pos));
  EXPECT_TRUE(same_bits(a.particles.vel, b.particles.vel));
  EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega));
  EXPECT_TRUE(same_bits(a.fluid.drag_force, b.fluid.drag_force));
  // The particles did move under the gas: a restart of a bed at rest would prove little.
  double top = 0.0;
  for (const Vec3& v : a.particles.vel) top = std::max(top, std::fabs(v.z));
  EXPECT_GT(top, 1e-3);
}

// The monitors continue the first run's rows (20 of them, as the straight
// run's, every digit the same) and the fluid series its frames.
TEST_F(CoupledRestart, MonitorsAndFramesContinue) {
  EXPECT_EQ(read_text(root_ / "resumed" / "monitors.csv"), read_text(root_ / "straight" / "monitors.csv"));
  const std::string pvd = read_text(root_ / "resumed" / "fluid.pvd");
  EXPECT_NE(pvd.find("fluid_000000.vtr"), std::string::npos) << pvd;
  EXPECT_EQ(pvd, read_text(root_ / "straight" / "fluid.pvd"));
}

// Refusals, each before anything runs or at the DEM server's clock check.
TEST_F(CoupledRestart, MismatchedOrMissingCheckpointsAreRefused) {
  const fs::path other = root_ / "other";
  // No folder; a folder without the DEM checkpoint.
  EXPECT_NE(restart_error(other, 0.006, (root_ / "nowhere").string()).find("not a folder"), std::string::npos);
  fs::create_directories(root_ / "fluid_only");
  fs::copy_file(root_ / "straight" / fluid_checkpoint_name, root_ / "fluid_only" / fluid_checkpoint_name);
  EXPECT_NE(restart_error(other, 0.006, (root_ / "fluid_only").string()).find("no checkpoint.wnc"), std::string::npos);
  // An end time the checkpoint has already reached.
  const std::string past = restart_error(other, 0.003, (root_ / "straight").string());
  EXPECT_NE(past.find("at or past the end time"), std::string::npos) << past;
  // The two sides from different steps (step 20's fluid, step 10's DEM):
  // the server's clock check refuses the MESH, naming both times.
  const fs::path mixed = root_ / "mixed";
  fs::create_directories(mixed);
  fs::copy_file(root_ / "straight" / fluid_checkpoint_name, mixed / fluid_checkpoint_name);
  fs::copy_file(root_ / "early" / "checkpoint.wnc", mixed / "checkpoint.wnc");
  const std::string clocks = restart_error(other, 0.006, mixed.string());
  EXPECT_NE(clocks.find("0.004"), std::string::npos) << clocks;
  EXPECT_NE(clocks.find("0.002"), std::string::npos) << clocks;
  // A damaged fluid checkpoint: one byte in the middle of its values.
  const fs::path fluid = mixed / fluid_checkpoint_name;
  {
    std::fstream f(fluid, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(fs::file_size(fluid) / 2));
    f.put('\x7f');
  }
  fs::copy_file(root_ / "straight" / "checkpoint.wnc", mixed / "checkpoint.wnc", fs::copy_options::overwrite_existing);
  const std::string corrupt = restart_error(other, 0.006, mixed.string());
  EXPECT_NE(corrupt.find("corrupt"), std::string::npos) << corrupt;
}
