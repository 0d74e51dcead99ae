#pragma once
// `winnow run CASE`: a coupled CFD-DEM run in one command. Starts the DEM
// server (`winnow dem serve`, a child process on a loopback address) and
// runs the built-in CFD solver as its client, through the C client library
// exactly as an outside CFD code would (DESIGN.md). Writes the fluid fields
// (fluid.pvd of .vtr frames), the particles (the server's particles.pvd),
// monitors.csv and, at the end, PNG plots of the monitors. Ctrl-C stops both
// sides cleanly with a checkpoint.
#include <cstdio>
#include <string>

namespace winnow {

struct CoupledRunOptions {
  std::string output_directory;  // overrides [output] directory when not empty
  double end_time = 0.0;         // overrides [simulation] end_time when > 0
  std::string winnow_binary;     // the `winnow` executable to start the server with; "" = this process's
  bool plots = true;             // PNG plots of the monitors at the end (needs python3-matplotlib)
  // Resume from the checkpoints both sides wrote after the same CFD step in
  // this folder (fluid_checkpoint.wnf, checkpoint.wnc); "" = start afresh.
  std::string restart_directory;
};

struct CoupledRunSummary {
  long cfd_steps = 0;        // taken by this run (a restart's after its checkpoint)
  long first_step = 1;       // the first of them: 1, or a restart's checkpoint step + 1
  double sim_time = 0.0;
  double wall_seconds = 0.0;
  bool interrupted = false;  // stopped by Ctrl-C (SIGINT) or SIGTERM
  int server_status = 0;     // the server's exit status
  // Largest per-step gas-volume imbalance of the CFD solver (StepStats::
  // mass_imbalance, docs/cfd.md "Mass conservation") over the run.
  double max_mass_imbalance = 0.0;
};

// Throws CaseError for bad input and std::runtime_error for a failed run
// (with what went wrong in words).
CoupledRunSummary run_coupled_case(const std::string& case_path, const CoupledRunOptions& options, std::FILE* log);

}  // namespace winnow
