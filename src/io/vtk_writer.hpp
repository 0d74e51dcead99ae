#pragma once
// VTK XML output that ParaView opens: particles as PolyData (.vtp, appended
// raw binary) and a .pvd collection that makes the frames a time series.
#include <string>
#include <vector>

#include "dem/particles.hpp"

namespace winnow {

void write_particles_vtp(const std::string& path, const HostParticles& p);
// Triangles (three vertices each) as PolyData polygons: mesh walls.
void write_triangles_vtp(const std::string& path, const std::vector<Vec3>& vertices);

// A .pvd time series, rewritten (atomically) each time a frame is added.
class PvdSeries {
 public:
  explicit PvdSeries(std::string path) : path_(std::move(path)) {}
  // `file` is relative to the .pvd's folder.
  void add(double time, const std::string& file);
  // Reads the frames an earlier run listed in this .pvd and keeps those
  // before `time` (a restart continues the series); returns how many.
  int keep_existing_before(double time);

 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> frames_;
};


}  // namespace winnow
