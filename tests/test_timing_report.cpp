// The timing reports of coupled runs (issue 15; docs/performance.md,
// "Timing reports"): rows of measured parts that add up to each CFD step,
// the merge of the two sides' reports into the paper's parts (He et al.
// 2020, Fig. 7), and a short `winnow run` of the default case that writes
// them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "drivers/coupled_run.hpp"
#include "drivers/coupled_timing.hpp"
#include "formats/timing_report.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double sum_of_parts(const std::map<std::string, double>& row) {
  double s = 0.0;
  for (const auto& [name, v] : row)
    if (name != "total" && name.rfind("at.", 0) != 0) s += v;
  return s;
}

}  // namespace

TEST(TimingReport, OtherIsWhatThePartsLeaveOfTheStep) {
  const fs::path d = scratch("winnow_timing_rows");
  {
    winnow::TimingReport r((d / "t.csv").string(), {"a", "b"});
    r.row(1, 1.0, {0.25, 0.5});
    r.row(2, 2.0, {1.0, 0.5});
    r.write_summary((d / "t.json").string(), {{"particles", 12.0}});
  }
  const auto rows = winnow::read_timing_csv((d / "t.csv").string());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows.at(1).at("other"), 0.25);
  EXPECT_DOUBLE_EQ(rows.at(2).at("other"), 0.5);
  const std::string json = read_text(d / "t.json");
  // Means over the two steps: a 0.625, b 0.5, other 0.375 of a 1.5 s step.
  EXPECT_NE(json.find("\"mean_step_seconds\": 1.5"), std::string::npos) << json;
  EXPECT_NE(json.find("\"a\": {\"mean_seconds\": 0.625, \"share\": 0.416667}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"other\": {\"mean_seconds\": 0.375, \"share\": 0.25}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"particles\": 12"), std::string::npos) << json;
  fs::remove_all(d);
}

TEST(TimingReport, ReadingRefusesAFileThatIsNotAReport) {
  const fs::path d = scratch("winnow_timing_bad");
  std::ofstream(d / "x.csv") << "time,a\n1,2\n";
  EXPECT_THROW(winnow::read_timing_csv((d / "x.csv").string()), std::runtime_error);
  std::ofstream(d / "y.csv") << "step,total,a\n1,2\n";
  EXPECT_THROW(winnow::read_timing_csv((d / "y.csv").string()), std::runtime_error);
  EXPECT_THROW(winnow::read_timing_csv((d / "missing.csv").string()), std::runtime_error);
  fs::remove_all(d);
}

// Made-up reports of two sides: the client sent from 10.00 to 10.03 s and
// then waited 0.6 s; the server was busy (its parts inside the client's
// wait: 0.45 s) from 10.02 s, so 0.01 s of the client's send was really the
// server at work (a preempted client): the socket had 0.03 - 0.01 + 0.04 s,
// the waiting is 0.6 + 0.01 - 0.45 s. The merged parts add up to the
// client's step.
TEST(CoupledTiming, TheClientsWaitIsSplitIntoTheServersParts) {
  const fs::path d = scratch("winnow_timing_merge");
  {
    winnow::TimingReport c((d / "c.csv").string(), {"exchange.prepare", "exchange.encode", "exchange.send",
                                                    "exchange.wait", "exchange.receive", "exchange.decode",
                                                    "exchange.apply", "cfd.solve", "output"},
                            {"send_start", "send_end"});
    c.row(1, 1.2, {0.01, 0.02, 0.03, 0.6, 0.04, 0.05, 0.06, 0.3, 0.07}, {10.0, 10.03});  // 0.02 s untimed
    c.row(2, 1.0, {0.01, 0.02, 0.03, 0.6, 0.04, 0.05, 0.06, 0.1, 0.07}, {12.0, 12.03});  // no server row: left out
  }
  {
    winnow::TimingReport s((d / "s.csv").string(), {"exchange.wait", "exchange.receive", "exchange.decode",
                                                    "exchange.upload", "dem.neighbour_list", "dem.pair_forces",
                                                    "dem.wall_forces_and_sum", "dem.integration", "dem.insertion",
                                                    "dem.outlets", "coupling.particle_void_fraction",
                                                    "coupling.fluid_force", "coupling.cells", "dem.diagnostics",
                                                    "exchange.download", "exchange.encode", "exchange.send",
                                                    "output"},
                            {"busy_start", "busy_end"});
    s.row(1, 2.0, {0.5, 0.03, 0.01, 0.02, 0.05, 0.1, 0.06, 0.04, 0.0, 0.0, 0.0, 0.07, 0.05, 0.01, 0.02, 0.02,
                   0.04, 0.9},
          {10.02, 10.47});
  }
  const long merged = winnow::merge_coupled_timing((d / "c.csv").string(), (d / "s.csv").string(),
                                                   (d / "m.csv").string(), (d / "m.json").string(), {});
  ASSERT_EQ(merged, 1);
  const auto rows = winnow::read_timing_csv((d / "m.csv").string());
  const auto& r = rows.at(1);
  EXPECT_DOUBLE_EQ(r.at("total"), 1.2);
  EXPECT_NEAR(r.at("exchange.waiting"), 0.6 + 0.01 - 0.45, 1e-12);
  EXPECT_NEAR(r.at("exchange.client_serialisation"), 0.01 + 0.02 + 0.05 + 0.06, 1e-12);
  EXPECT_NEAR(r.at("exchange.socket"), 0.03 - 0.01 + 0.04, 1e-12);
  EXPECT_NEAR(r.at("exchange.server_serialisation"), 0.01 + 0.02 + 0.02 + 0.02, 1e-12);
  EXPECT_NEAR(r.at("other"), 0.02, 1e-12);  // the client's untimed rest
  EXPECT_NEAR(sum_of_parts(r), 1.2, 1e-12);
  EXPECT_EQ(r.size(), winnow::coupled_timing_parts().size() + 2);  // total and other; no marks
  fs::remove_all(d);
}

// 10 CFD steps of the default case: both sides write their reports and
// `winnow run` merges them. Each row's parts add up to its step by
// construction ("other" is the rest); what can fail is that the timed
// parts miss the work: the untimed rest of each step is host bookkeeping of
// microseconds against steps of tens of milliseconds, so "other" stays
// under 20 % of the step with a wide margin (it is below 1 % when quiet).
TEST(CoupledTiming, AShortRunWritesReportsWhosePartsCoverTheStep) {
  const fs::path dir = scratch("winnow_timing_run");
  winnow::CoupledRunOptions o;
  o.output_directory = dir.string();
  o.end_time = 0.002;  // 10 CFD steps of 0.2 ms, 10 DEM sub-steps each
  o.winnow_binary = WINNOW_BINARY;
  o.plots = false;
  std::FILE* log = std::tmpfile();
  const winnow::CoupledRunSummary s =
      winnow::run_coupled_case(std::string(WINNOW_SOURCE_DIR) + "/cases/bubbling_bed/case.toml", o, log);
  std::fclose(log);
  ASSERT_EQ(s.cfd_steps, 10);
  for (const char* f : {"timing.csv", "timing.json", "cfd_timing.csv", "cfd_timing.json", "dem_timing.csv",
                        "dem_timing.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto merged = winnow::read_timing_csv((dir / "timing.csv").string());
  const auto server = winnow::read_timing_csv((dir / "dem_timing.csv").string());
  ASSERT_EQ(merged.size(), 10u);
  ASSERT_EQ(server.size(), 10u);
  double other = 0.0, total = 0.0, waiting = 0.0;
  for (const auto& [step, r] : merged) {
    EXPECT_NEAR(sum_of_parts(r), r.at("total"), 1e-9 * r.at("total") + 1e-12) << "step " << step;
    for (const auto& [name, v] : r) {
      if (name != "other" && name != "exchange.waiting") {
        EXPECT_GE(v, 0.0) << name << ", step " << step;
      }
    }
    EXPECT_GT(r.at("cfd.solve"), 0.0);
    EXPECT_GT(r.at("dem.pair_forces"), 0.0);
    EXPECT_GT(r.at("dem.integration"), 0.0);
    EXPECT_GT(r.at("coupling.fluid_force"), 0.0);
    EXPECT_GT(r.at("coupling.cells"), 0.0);
    EXPECT_GT(r.at("exchange.socket"), 0.0);
    other += r.at("other");
    waiting += r.at("exchange.waiting");
    total += r.at("total");
  }
  EXPECT_LT(other, 0.2 * total);
  // The server's parts inside the client's wait cannot exceed it, up to the
  // microseconds between the server reading FIELDS and the client's send
  // returning.
  EXPECT_GT(waiting, -1e-3) << read_text(dir / "timing.csv") << read_text(dir / "dem_timing.csv");
  double server_other = 0.0, server_total = 0.0;
  for (const auto& [step, r] : server) {
    server_other += r.at("other");
    server_total += r.at("total");
  }
  EXPECT_LT(server_other, 0.2 * server_total);
  const std::string json = read_text(dir / "timing.json");
  EXPECT_NE(json.find("\"particles\": 9240"), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps\": 10"), std::string::npos) << json;
  fs::remove_all(dir);
}
