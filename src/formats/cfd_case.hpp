#pragma once
// The fluid side of a coupled case: the [cfd] table of the case file
// (keys documented in docs/case-file.md), read into the built-in solver's
// own structs.
#include <string>

#include "cfd/boundary.hpp"
#include "cfd/grid.hpp"
#include "cfd/settings.hpp"

namespace winnow {

struct CfdCase {
  cfd::Grid grid;
  cfd::Boundaries boundaries;
  cfd::FluidProperties fluid;  // gravity from [simulation] gravity
  cfd::SolverSettings solver;
  double end_time = 0.0;         // [simulation] end_time
  double output_interval = 0.0;  // s between fluid frames; 0 = [output] interval
  std::string output_directory;  // [output] directory, resolved
  double progress_interval = 2.0;
};

// Throws CaseError ("file:line:column: [cfd] key: what is wrong"), also when
// the case has no [cfd] table (then it is a DEM-only case).
CfdCase read_cfd_case(const std::string& path);

}  // namespace winnow
