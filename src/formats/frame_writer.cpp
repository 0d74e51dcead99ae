#include "formats/frame_writer.hpp"

#include <filesystem>
#include <fmt/format.h>

namespace winnow {

FrameWriter::FrameWriter(const std::string& dir, double time)
    : dir_(dir), series_((std::filesystem::path(dir) / "particles.pvd").string()), start_time_(time) {
  std::filesystem::create_directories(dir);
  if (time > 0.0) frames_ = series_.keep_existing_before(time);
}

namespace {

// A device array as a frame column: copied to the host only while the
// writer writes it.
template <class T>
ParticleColumn column_of(std::string name, std::string type, int components, const DeviceArray<T>& a) {
  return {std::move(name), std::move(type), components, sizeof(T), [&a](std::vector<unsigned char>& out) {
            out.resize(a.bytes());
            copy_device_to_host(out.data(), a.data(), a.bytes());
          }};
}

// The particles' indices in id order (frames list particles by id, so a
// frame does not depend on the memory order the neighbour list chose).
std::vector<int> order_by_id(const DeviceArray<std::int64_t>& ids_on_device) {
  std::vector<int> order;
  order.reserve(ids_on_device.size());
  for (std::size_t k : index_by_id(ids_on_device.to_host()))
    if (k != std::size_t(-1)) order.push_back(int(k));
  return order;
}

}  // namespace

void FrameWriter::write(DemSystem& sys) {
  const std::string name = fmt::format("particles_{:06d}.vtp", frames_);
  const Particles& p = sys.particles();
  write_particles_vtp((std::filesystem::path(dir_) / name).string(), order_by_id(p.id),
                      column_of("position", "Float64", 3, p.pos),
                      {column_of("id", "Int64", 1, p.id), column_of("type", "Int32", 1, p.material),
                       column_of("radius", "Float64", 1, p.radius), column_of("velocity", "Float64", 3, p.vel),
                       column_of("angular_velocity", "Float64", 3, p.omega),
                       column_of("force", "Float64", 3, p.force)});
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
