#pragma once
// `winnow dem CASE`: runs a DEM case to its end time, writing VTK frames, a
// progress line and checkpoints (OUTPUT/checkpoint.wnc).
#include <cstdio>
#include <string>

#include "core/device_memory.hpp"
#include "dem/diagnostics.hpp"
#include "formats/case_file.hpp"

namespace winnow {

struct RunOptions {
  std::string output_directory;  // overrides [output] directory when not empty
  double end_time = 0.0;         // overrides [simulation] end_time when > 0
  std::string restart_file;      // continue from this checkpoint when not empty
};

struct RunSummary {
  long steps = 0;
  double sim_time = 0.0;
  double wall_seconds = 0.0;
  int frames = 0;
  long rebuilds = 0;
  Diagnostics final_state;
  std::string output_directory;
  TransferCounters step_copies;  // host<->device copies made by the steps (not by output)
};

// Takes the case by value: its spheres are released once the system holds
// them (a large bed's host copy, 196 B a sphere; pass std::move(c) when the
// caller is done with it).
RunSummary run_dem_case(DemCase c, const RunOptions& options, std::FILE* log);

}  // namespace winnow
