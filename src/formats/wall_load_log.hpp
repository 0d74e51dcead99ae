#pragma once
// wall_load.csv: the mean force that all walls and triangle meshes together
// exert on the particles over each interval (DemSystem::wall_impulse). One
// row per [output] wall_load_interval of simulated time. With it a bed's
// momentum balance closes: in a fluidized bed the gas carries the bed's
// weight less what the distributor and the side walls carry
// (docs/case-file.md, "Wall load").
#include <cstdio>
#include <string>

#include "core/vec3.hpp"

namespace winnow {

class WallLoadLog {
 public:
  // Rows start from `time` and impulse `start` (a restarted run appends to
  // the first run's file after dropping its rows later than `time`; its
  // first row averages from the restart). A row for a time not later than
  // the last row's is skipped.
  WallLoadLog(const std::string& path, Vec3 start, double time);
  ~WallLoadLog();
  WallLoadLog(const WallLoadLog&) = delete;
  WallLoadLog& operator=(const WallLoadLog&) = delete;
  void row(double time, Vec3 impulse);

 private:
  std::FILE* file_ = nullptr;
  Vec3 last_impulse_;
  double last_time_ = 0.0;
};

}  // namespace winnow
