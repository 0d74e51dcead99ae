// `winnow run` end to end (issue 6), shortened: the default case
// (cases/bubbling_bed) for 10 ms of simulated time, the DEM server as a
// child process and the built-in CFD solver as its client. Checks the
// outputs a user opens and what the monitors must hold.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "drivers/coupled_run.hpp"
#include "formats/checkpoint.hpp"
#include "formats/fluid_checkpoint.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<double>> csv_rows(const fs::path& f) {
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(CoupledRun, BubblingBedShortRunWritesFluidParticlesAndMonitors) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_run_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  winnow::CoupledRunOptions o;
  o.output_directory = dir.string();
  o.end_time = 0.01;  // 50 CFD steps of 0.2 ms
  o.winnow_binary = WINNOW_BINARY;
  o.plots = false;
  std::FILE* log = std::tmpfile();
  const winnow::CoupledRunSummary r =
      winnow::run_coupled_case(std::string(WINNOW_SOURCE_DIR) + "/cases/bubbling_bed/case.toml", o, log);
  std::fclose(log);
  EXPECT_EQ(r.cfd_steps, 50);
  EXPECT_NEAR(r.sim_time, 0.01, 1e-12);
  EXPECT_EQ(r.server_status, 0);
  EXPECT_FALSE(r.interrupted);
  // Gas-phase mass conservation every step: the discrete continuity
  // equation with the DEM's changing void fraction holds to the pressure
  // solver's tolerance (1e-8).
  EXPECT_LT(r.max_mass_imbalance, 1e-6);
  EXPECT_GT(r.max_mass_imbalance, 0.0);
  // One monitor row per CFD step; the cells hold the 9,240 beads' whole
  // volume (conservative shares); the server's summary counts them.
  const auto rows = csv_rows(dir / "monitors.csv");
  ASSERT_EQ(rows.size(), 50u);
  const double beads = 9240 * M_PI / 6.0 * std::pow(1.2e-3, 3);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 9u);
    EXPECT_NEAR(row[8] / beads, 1.0, 1e-9);
    EXPECT_EQ(row[7], 9240.0);
    EXPECT_TRUE(std::isfinite(row[1]) && std::isfinite(row[6]));
  }
  EXPECT_NEAR(rows.back()[0], 0.01, 1e-12);
  // Fluid and particle series that ParaView opens; the server's checkpoint.
  EXPECT_NE(read_text(dir / "fluid.pvd").find("fluid_000001.vtr"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "fluid_000000.vtr"));
  EXPECT_NE(read_text(dir / "particles.pvd").find("particles_000001.vtp"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "checkpoint.wnc"));
  EXPECT_NE(read_text(dir / "dem_server.log").find("done: 500 DEM steps, 50 CFD steps"), std::string::npos)
      << read_text(dir / "dem_server.log");
  fs::remove_all(dir);
}

// Ctrl-C (SIGINT to `winnow run`, as a terminal sends it) stops both sides
// cleanly: the run exits 130 after telling the DEM server to end, and the
// server writes its final frame and checkpoint at the CFD step reached, and
// the CFD side its own.
TEST(CoupledRun, InterruptStopsBothSidesWithACheckpoint) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_run_int_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string case_path = std::string(WINNOW_SOURCE_DIR) + "/cases/bubbling_bed/case.toml";
  std::vector<std::string> argv = {WINNOW_BINARY, "run", case_path, "--end-time", "5", "-o", dir.string(), "--no-plots"};
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  const std::string log = (fs::temp_directory_path() / ("winnow_run_int_" + std::to_string(::getpid()) + ".log")).string();
  posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, args[0], &files, nullptr, args.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  for (int i = 0; i < 1200 && (!fs::exists(dir / "monitors.csv") || csv_rows(dir / "monitors.csv").size() < 20); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGINT);
  int status = 0;
  for (int i = 0; i < 1200 && waitpid(pid, &status, WNOHANG) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (waitpid(pid, &status, WNOHANG) == 0 && !WIFEXITED(status)) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "winnow run did not stop within 60 s of SIGINT:\n" << read_text(log);
  }
  ASSERT_TRUE(WIFEXITED(status)) << read_text(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(log);
  EXPECT_NE(read_text(log).find("stopped at t ="), std::string::npos) << read_text(log);
  const auto rows = csv_rows(dir / "monitors.csv");
  ASSERT_GE(rows.size(), 20u);
  EXPECT_NE(read_text(dir / "dem_server.log").find("done:"), std::string::npos) << read_text(dir / "dem_server.log");
  const winnow::DemState state = winnow::read_checkpoint((dir / "checkpoint.wnc").string());
  EXPECT_NEAR(state.time, rows.back()[0], 1e-9);
  // The fluid side's checkpoint is of the same CFD step: `--restart` resumes
  // from the pair (tests/test_coupled_restart.cpp).
  const winnow::FluidCheckpoint fluid = winnow::read_fluid_checkpoint((dir / winnow::fluid_checkpoint_name).string());
  EXPECT_EQ(fluid.step, long(rows.size()));
  EXPECT_NEAR(fluid.flow.time, state.time, 1e-9);
  fs::remove_all(dir);
  fs::remove(log);
}

// [link] listen: `winnow run` uses a loopback address and refuses anything
// else, naming the key, before it starts the server (issue 16: it ignored
// the key, even "http://x").
TEST(CoupledRun, ListenAddressIsHonouredOnLoopbackAndRefusedOtherwise) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_run_listen_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string base = read_text(std::string(WINNOW_SOURCE_DIR) + "/cases/bubbling_bed/case.toml");
  auto run_with = [&](const std::string& listen) {
    const fs::path c = dir / "case.toml";
    std::ofstream(c) << base << "\n[link]\nlisten = \"" << listen << "\"\n";
    winnow::CoupledRunOptions o;
    o.output_directory = (dir / "out").string();
    o.end_time = 0.0004;  // 2 CFD steps
    o.winnow_binary = WINNOW_BINARY;
    o.plots = false;
    std::FILE* log = std::tmpfile();
    std::string error;
    try {
      winnow::run_coupled_case(c.string(), o, log);
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::fclose(log);
    return error;
  };
  const std::string bad = run_with("http://x");
  EXPECT_NE(bad.find("[link] listen"), std::string::npos) << bad;
  const std::string wide = run_with("tcp://0.0.0.0:0");
  EXPECT_NE(wide.find("reaches beyond this machine"), std::string::npos) << wide;
  EXPECT_EQ(run_with("unix:" + (dir / "dem.sock").string()), "");
  EXPECT_NE(read_text(dir / "out/dem_server.log").find("listening on unix:"), std::string::npos)
      << read_text(dir / "out/dem_server.log");
  fs::remove_all(dir);
}
