#pragma once
// A DEM case read from a TOML file (keys documented in docs/case-file.md).
#include <string>
#include <vector>

#include "coupling/fluid_coupling.hpp"
#include "dem/dem_system.hpp"
#include "dem/material.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct OutputSettings {
  std::string directory;            // absolute or relative to the working directory
  double interval = 0.0;            // simulated seconds between VTK frames; 0 = first and last only
  double progress_interval = 2.0;   // wall-clock seconds between progress lines
  double checkpoint_interval = 0.0; // simulated seconds between checkpoints; 0 = at the end only
  double outlet_interval = 0.0;     // simulated seconds between outlets.csv rows; 0 = the frame interval
  double outlet_row_interval() const { return outlet_interval > 0.0 ? outlet_interval : interval; }
  double wall_load_interval = 0.0;  // simulated seconds between wall_load.csv rows; 0 = no wall_load.csv
};

// The DEM server's side of the coupling link (docs/protocol.md).
struct LinkSettings {
  std::string listen = "tcp://127.0.0.1:0";  // loopback, a free port
  double timeout = 600.0;                    // s, any single wait on the CFD client
  std::int64_t max_cells = 16777216;         // bounds every message length
};

// A [[wall]] type = "box" as the case gives it (the container's six planes
// are in DemCase::walls): particles belong inside it.
struct ContainerBox {
  int table = 0;  // the [[wall]] table's number, from 1
  Vec3 lo, hi;
};

struct DemCase {
  std::string file;
  std::string name;  // case folder name, used in messages
  std::vector<Material> materials;
  std::vector<PairOverride> overrides;
  std::vector<Wall> walls;
  std::vector<int> wall_table;  // the [[wall]] table (from 1) each wall came from
  std::vector<ContainerBox> containers;
  std::vector<std::string> outlet_names;  // settings.outlets holds the geometry
  HostParticles particles;
  DemSettings settings;  // time step already chosen and checked
  double end_time = 0.0;
  double rayleigh_time = 0.0;  // of the smallest particle
  OutputSettings output;
  CouplingSettings coupling;  // [coupling]: used when coupled to a CFD code
  LinkSettings link;          // [link]: `winnow dem serve`
  bool has_cfd = false;       // a [cfd] table: a coupled case (`winnow run`)
};

// Throws CaseError ("file:line:column: [table] key: what is wrong") on bad input.
DemCase read_dem_case(const std::string& path);

}  // namespace winnow
