// The winnow command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "io/case_file.hpp"
#include "io/dem_run.hpp"

namespace {

int run_dem(const std::string& case_path, const winnow::RunOptions& options) {
  const winnow::DemCase c = winnow::read_dem_case(case_path);
  winnow::run_dem_case(c, options, stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Winnow: coupled CFD-DEM for dense gas-solid flows"};
  app.set_version_flag("--version", "winnow 0.1.0");
  app.require_subcommand(1);

  std::string case_path;
  winnow::RunOptions options;
  CLI::App* dem = app.add_subcommand("dem", "Run a DEM-only case (packing, hoppers, drums)");
  dem->add_option("case", case_path, "Case file (TOML)")->required()->check(CLI::ExistingFile);
  dem->add_option("-o,--output", options.output_directory, "Output folder (overrides [output] directory)");
  dem->add_option("--end-time", options.end_time, "Simulated end time in s (overrides [simulation] end_time)")
      ->check(CLI::PositiveNumber);
  dem->add_option("--restart", options.restart_file, "Continue from a checkpoint (OUTPUT/checkpoint.wnc)")
      ->check(CLI::ExistingFile);

  CLI11_PARSE(app, argc, argv);
  try {
    if (dem->parsed()) return run_dem(case_path, options);
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "\nwinnow: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
