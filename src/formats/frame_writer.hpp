#pragma once
// Particle (and mesh-wall) frames of a run as VTK files with a ParaView
// series: OUTPUT/particles_NNNNNN.vtp listed in particles.pvd, and the
// mesh walls once (mesh_NAME.vtp) or, when they move, with every frame.
#include <cmath>
#include <string>
#include <vector>

#include "dem/dem_system.hpp"
#include "formats/vtk_writer.hpp"

namespace winnow {

class FrameWriter {
 public:
  // A restarted run keeps the frames the first run wrote before `time`.
  FrameWriter(const std::string& dir, double time);
  void write(DemSystem& sys);
  int frames() const { return frames_; }

 private:
  void write_meshes(DemSystem& sys);
  std::string dir_;
  PvdSeries series_;
  double start_time_;
  int frames_ = 0;
  std::vector<PvdSeries> mesh_series_;
};

// The first multiple of `interval` after time t (by more than half a step dt);
// infinity when interval <= 0 (no periodic output).
inline double next_multiple(double interval, double t, double dt) {
  if (interval <= 0.0) return INFINITY;
  return (std::floor((t + 0.5 * dt) / interval) + 1.0) * interval;
}

}  // namespace winnow
