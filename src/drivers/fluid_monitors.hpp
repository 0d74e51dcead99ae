#pragma once
// Monitored quantities of a coupled run, from the per-cell fields the CFD
// side holds (docs/case-file.md, "Results of `winnow run`"), and their CSV.
#include <cstdio>
#include <string>
#include <vector>

#include "cfd/grid.hpp"
#include "core/vec3.hpp"

namespace winnow {

struct Monitors {
  double time = 0.0;
  // The mean pressure at the bottom face minus that at the top face (each
  // extrapolated from the two cell layers next to it), less the gas's own
  // hydrostatic head rho_g |g_z| H: what the particles hold up (the bed's
  // buoyant weight per area once fluidized), Pa.
  double bed_pressure_drop = 0.0;
  // The height below which 95% of the solid volume (sum of (1 - eps) V over
  // the cell layers) lies, m above the grid's bottom.
  double bed_height = 0.0;
  // From the DEM server's summary (docs/protocol.md, DEM_SUMMARY): the
  // particles' mass-weighted mean velocity, their kinetic energy
  // (translational + rotational) and their count.
  Vec3 mean_particle_velocity;
  double particle_kinetic_energy = 0.0;
  double particles = 0.0;
  double solid_volume = 0.0;  // sum (1 - eps) V over the cells, m^3
};

// `dem_summary`: the WINNOW_DEM_SUMMARY_VALUES numbers of the last exchange.
Monitors measure_monitors(double time, const cfd::Grid& grid, const std::vector<double>& pressure,
                          const std::vector<double>& void_fraction, const double* dem_summary, double gas_density,
                          double gravity_z);

class MonitorLog {
 public:
  // With `resume_time` > 0 (a restart), rows after it are dropped and new
  // ones appended; otherwise the file starts afresh.
  explicit MonitorLog(const std::string& path, double resume_time = 0.0);
  ~MonitorLog();
  MonitorLog(const MonitorLog&) = delete;
  MonitorLog& operator=(const MonitorLog&) = delete;
  void row(const Monitors& m);

 private:
  std::FILE* f_ = nullptr;
};

}  // namespace winnow
