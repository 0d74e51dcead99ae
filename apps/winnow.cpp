// The winnow command line.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "drivers/coupled_run.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"
#include "server/dem_server.hpp"
#include "winnow/client.h"

namespace {

int run_dem(const std::string& case_path, const winnow::RunOptions& options) {
  winnow::DemCase c = winnow::read_dem_case(case_path);
  winnow::run_dem_case(std::move(c), options, stdout);
  return 0;
}

int serve_dem(const std::string& case_path, const winnow::ServeOptions& options) {
  winnow::DemCase c = winnow::read_dem_case(case_path);
  return winnow::serve_dem_case(std::move(c), options, stdout);
}

// One "key value" line each, for people and for scripts (run-coupled
// --restart reads time_s).
int describe_checkpoint(const std::string& path) {
  const winnow::DemState s = winnow::read_checkpoint(path);
  std::printf("time_s %.17g\nsteps %ld\ntime_step_s %.17g\nparticles %zu\nfluid_forces %s\n", s.time, s.steps,
              s.time_step, s.particles.size(), s.fluid.present ? "yes" : "no");
  return 0;
}

int run_coupled(const std::string& case_path, const winnow::CoupledRunOptions& options) {
  const winnow::CoupledRunSummary r = winnow::run_coupled_case(case_path, options, stdout);
  return r.interrupted ? 130 : 0;
}

// `winnow run` and `winnow dem serve` are the two halves of a coupled run,
// whose OpenMP teams take turns on the same cores (and share them with the
// CFD code's processes): threads that spin while they wait stall whenever a
// partner thread has lost its core. Unless the user chose otherwise, they
// run with OMP_WAIT_POLICY=passive (threads sleep at once). The runtime
// reads it when it loads, so the process starts itself again with it set.
// Measured (docs/performance.md): the bubbling bed's first 0.1 s took 27.5 s
// active and 26.2 s passive on an idle 2-core machine, 82.5 s and 40.1 s
// beside one busy process.
void run_coupled_processes_passively(int argc, char** argv) {
  const bool coupled = (argc > 1 && std::strcmp(argv[1], "run") == 0) ||
                       (argc > 2 && std::strcmp(argv[1], "dem") == 0 && std::strcmp(argv[2], "serve") == 0);
  if (!coupled || std::getenv("OMP_WAIT_POLICY")) return;
  setenv("OMP_WAIT_POLICY", "passive", 1);
  execv("/proc/self/exe", argv);  // returns only on failure: then go on as we are
}

}  // namespace

int main(int argc, char** argv) {
  run_coupled_processes_passively(argc, argv);
  CLI::App app{"Winnow: coupled CFD-DEM for dense gas-solid flows"};
  app.set_version_flag("--version", std::string("winnow ") + winnow_version());
  app.require_subcommand(1);

  std::string case_path;
  winnow::RunOptions options;
  CLI::App* dem = app.add_subcommand("dem", "Run a DEM-only case (packing, hoppers, drums)");
  // Not ->required(): `winnow dem serve CASE` takes its case after "serve".
  dem->add_option("case", case_path, "Case file (TOML)")->check(CLI::ExistingFile);
  dem->add_option("-o,--output", options.output_directory, "Output folder (overrides [output] directory)");
  dem->add_option("--end-time", options.end_time, "Simulated end time in s (overrides [simulation] end_time)")
      ->check(CLI::PositiveNumber);
  dem->add_option("--restart", options.restart_file, "Continue from a checkpoint (OUTPUT/checkpoint.wnc)")
      ->check(CLI::ExistingFile);

  std::string serve_case;
  winnow::ServeOptions serve;
  CLI::App* serve_cmd = dem->add_subcommand(
      "serve", "Run the DEM side of a coupled case: listen for a CFD client (docs/protocol.md)");
  serve_cmd->add_option("case", serve_case, "Case file (TOML)")->required()->check(CLI::ExistingFile);
  serve_cmd->add_option("--listen", serve.listen, "Address to listen on (overrides [link] listen), e.g. "
                                                  "tcp://127.0.0.1:5000, tcp://[::1]:0, unix:/tmp/winnow.sock");
  serve_cmd->add_option("--address-file", serve.address_file,
                        "Write the address the server listens on (with the port it got) to this file");
  serve_cmd->add_option("-o,--output", serve.output_directory, "Output folder (overrides [output] directory)");
  serve_cmd->add_option("--end-time", serve.end_time, "Simulated end time in s (overrides [simulation] end_time)")
      ->check(CLI::PositiveNumber);
  serve_cmd->add_option("--progress-end-time", serve.progress_end_time,
                        "End time the progress line counts towards (the CFD client's), if not the server's")
      ->check(CLI::PositiveNumber);
  serve_cmd->add_option("--restart", serve.restart_file, "Continue from a checkpoint (OUTPUT/checkpoint.wnc)")
      ->check(CLI::ExistingFile);
  dem->require_subcommand(0, 1);

  std::string run_case;
  winnow::CoupledRunOptions run_options;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run a coupled CFD-DEM case: the DEM server and the built-in CFD solver on loopback");
  run_cmd->add_option("case", run_case, "Case file (TOML) with a [cfd] table")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("-o,--output", run_options.output_directory, "Output folder (overrides [output] directory)");
  run_cmd->add_option("--end-time", run_options.end_time, "Simulated end time in s (overrides [simulation] end_time)")
      ->check(CLI::PositiveNumber);
  run_cmd->add_flag("!--no-plots", run_options.plots, "Do not write the PNG plots of the monitors at the end");
  run_cmd->add_option("--restart", run_options.restart_directory,
                      "Resume from the checkpoints of both sides in this folder (a run's output folder: "
                      "fluid_checkpoint.wnf and checkpoint.wnc)");

  std::string checkpoint_path;
  CLI::App* checkpoint_cmd = app.add_subcommand(
      "checkpoint", "Print a checkpoint's time, step count, DEM step and particle count (after checking it)");
  checkpoint_cmd->add_option("file", checkpoint_path, "Checkpoint (OUTPUT/checkpoint.wnc)")
      ->required()
      ->check(CLI::ExistingFile);

  CLI11_PARSE(app, argc, argv);
  try {
    if (checkpoint_cmd->parsed()) return describe_checkpoint(checkpoint_path);
    if (run_cmd->parsed()) return run_coupled(run_case, run_options);
    if (serve_cmd->parsed()) return serve_dem(serve_case, serve);
    if (dem->parsed()) {
      if (case_path.empty()) {
        std::fprintf(stderr, "winnow dem: give a case file (winnow dem CASE), or `winnow dem serve CASE`\n");
        return 2;
      }
      return run_dem(case_path, options);
    }
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "\nwinnow: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
