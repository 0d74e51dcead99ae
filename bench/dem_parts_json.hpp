#pragma once
// The DEM step's parts over a benchmark's timed steps, as the "parts"
// member of its JSON line in the timing reports' names and shape
// (docs/performance.md, "Timing reports": mean seconds a step; "other" is
// what no part covers), so scripts/plot_timing.py draws it as it draws them.
#include <cstdio>
#include <string>

#include "dem/dem_system.hpp"

namespace winnow::bench {

inline std::string dem_parts_json(const DemTimings& t, double seconds, long steps) {
  const double per = 1.0 / double(steps);
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "\"parts\":{\"dem.neighbour_list\":{\"mean_seconds\":%.6g},\"dem.pair_forces\":{\"mean_seconds\":%.6g},"
                "\"dem.wall_forces_and_sum\":{\"mean_seconds\":%.6g},\"dem.integration\":{\"mean_seconds\":%.6g},"
                "\"dem.insertion\":{\"mean_seconds\":%.6g},\"dem.outlets\":{\"mean_seconds\":%.6g},"
                "\"other\":{\"mean_seconds\":%.6g}}",
                t.neighbour_list * per, t.pair_forces * per, t.wall_forces_and_sum * per, t.integration * per,
                t.insertion * per, t.outlets * per, (seconds - t.total()) * per);
  return buf;
}

}  // namespace winnow::bench
