#include "formats/frame_writer.hpp"

#include <filesystem>
#include <fmt/format.h>

namespace winnow {

FrameWriter::FrameWriter(const std::string& dir, double time)
    : dir_(dir), series_((std::filesystem::path(dir) / "particles.pvd").string()), start_time_(time) {
  std::filesystem::create_directories(dir);
  if (time > 0.0) frames_ = series_.keep_existing_before(time);
}

void FrameWriter::write(DemSystem& sys) {
  const std::string name = fmt::format("particles_{:06d}.vtp", frames_);
  write_particles_vtp((std::filesystem::path(dir_) / name).string(), sys.particles_by_id());
  series_.add(sys.time(), name);
  write_meshes(sys);
  ++frames_;
}

// Mesh walls: once if they stand still, else with every frame (mesh_<name>.pvd).
void FrameWriter::write_meshes(DemSystem& sys) {
  const MeshWalls& m = sys.meshes();
  if (m.empty() || (frames_ > 0 && !m.any_moving())) return;
  for (std::size_t k = 0; k < m.names().size(); ++k) {
    const std::string stem = "mesh_" + m.names()[k];
    const std::string name = m.any_moving() ? fmt::format("{}_{:06d}.vtp", stem, frames_) : stem + ".vtp";
    write_triangles_vtp((std::filesystem::path(dir_) / name).string(), m.world_vertices(int(k)));
    if (!m.any_moving()) continue;
    if (mesh_series_.size() <= k) {
      mesh_series_.emplace_back((std::filesystem::path(dir_) / (stem + ".pvd")).string());
      if (start_time_ > 0.0) mesh_series_.back().keep_existing_before(start_time_);
    }
    mesh_series_[k].add(sys.time(), name);
  }
}

}  // namespace winnow
