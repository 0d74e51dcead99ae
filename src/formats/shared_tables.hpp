#pragma once
// The case-file tables both sides of a coupled case read: [simulation]
// (end time, gravity, the DEM step) and [output]. One reading of each, with
// one set of defaults and checks, used by the DEM reader (formats/case_file.cpp)
// and the built-in CFD solver's (formats/cfd_case.cpp), so the two cannot
// disagree on what a key means or let a bad value through on one side.
#include <string>

#include "core/vec3.hpp"
#include "dem/time_step.hpp"  // default_rayleigh_fraction
#include "formats/case_file.hpp"
#include "formats/toml_reader.hpp"

namespace winnow {

struct SimulationTable {
  double end_time = 0.0;           // s, > 0
  double time_step = 0.0;          // s; 0 = from the Rayleigh time
  double rayleigh_fraction = default_rayleigh_fraction;
  Vec3 gravity{0.0, 0.0, -9.81};   // m/s^2
};

// `top` is the whole file's reader; throws CaseError naming file, line and key.
SimulationTable read_simulation_table(TableReader& top);
// The output folder resolved against the case file's folder (`file`).
OutputSettings read_output_table(TableReader& top, const std::string& file);

}  // namespace winnow
