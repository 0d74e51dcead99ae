#pragma once
// VTK XML output that ParaView opens: particles as PolyData (.vtp, appended
// raw binary), fluid fields on a rectilinear grid (.vtr), and a .pvd
// collection that makes the frames a time series.
#include <functional>
#include <string>
#include <vector>

#include "dem/particles.hpp"

namespace winnow {

void write_particles_vtp(const std::string& path, const HostParticles& p);

// One array of a particle frame, fetched only when the writer reaches it
// and written in the frame's order, so a frame of millions of spheres holds
// one array at a time rather than a host copy of every particle (issue 15).
struct ParticleColumn {
  std::string name, type;   // VTK's: "velocity", "Float64"
  int components;
  std::size_t value_bytes;  // per particle
  std::function<void(std::vector<unsigned char>&)> fetch;  // its values, in the system's order
};
// The same file as above, of the particles order[0], order[1], ...: the
// position column, then id, type, radius, velocity, angular_velocity and
// force (point_data in that order). Throws std::logic_error if a column
// fetches the wrong number of bytes.
void write_particles_vtp(const std::string& path, const std::vector<int>& order, const ParticleColumn& position,
                         const std::vector<ParticleColumn>& point_data);
// Triangles (three vertices each) as PolyData polygons: mesh walls.
void write_triangles_vtp(const std::string& path, const std::vector<Vec3>& vertices);

// A field per cell of a rectilinear grid: `components` values per cell, cells
// in x-fastest order (i + nx (j + ny k)).
struct CellField {
  std::string name;
  int components = 1;
  std::vector<double> values;
};
// A rectilinear grid (.vtr) with face coordinates x, y, z (n+1 per axis) and
// cell data: the fluid fields. Throws std::invalid_argument for a field of
// the wrong size.
void write_rectilinear_vtr(const std::string& path, const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& z, const std::vector<CellField>& cell_data);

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
