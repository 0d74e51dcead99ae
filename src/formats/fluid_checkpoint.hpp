#pragma once
// The built-in CFD solver's checkpoint (`winnow run`): the solver state a
// step carries to the next (cfd/flow_state.hpp) and the CFD step it was
// taken after, in the section-file layout of the DEM checkpoint with its
// own magic, WINNOWCF (docs/checkpoint-format.md, "The fluid checkpoint").
// `winnow run CASE --restart DIR` reads DIR/fluid_checkpoint.wnf with the
// DEM server's DIR/checkpoint.wnc, written after the same CFD step.
#include <string>

#include "cfd/flow_state.hpp"
#include "formats/section_file.hpp"

namespace winnow {

constexpr unsigned fluid_checkpoint_format_version = 1;
constexpr const char* fluid_checkpoint_name = "fluid_checkpoint.wnf";

struct FluidCheckpoint {
  long step = 0;          // the CFD steps completed
  int cells[3] = {0, 0, 0};  // the grid it was written from, nx ny nz
  cfd::FlowState flow;
};

// Atomic (temporary file, fsync, rename), as the DEM checkpoint.
void write_fluid_checkpoint(const std::string& path, const FluidCheckpoint& c);
// Throws CheckpointError saying what is wrong (not one, another version,
// truncated, corrupt, sections of the wrong length).
FluidCheckpoint read_fluid_checkpoint(const std::string& path);

}  // namespace winnow
