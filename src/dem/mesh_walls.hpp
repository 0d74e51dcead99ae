#pragma once
// Triangle-mesh walls (from STL files): the triangles of every mesh in its
// own body frame (the mesh as loaded, at t = 0), binned once into a sparse
// grid of cells about a particle diameter wide. Each triangle is listed in
// every cell from which a sphere of the largest radius could reach it, so a
// particle tests only the triangles of the one cell it is in, however many
// triangles the mesh has. A moving mesh keeps its bins: particles are taken
// into the body frame instead (rigid_motion.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "core/device_array.hpp"
#include "dem/contact_law.hpp"
#include "dem/mesh_contact_slot.hpp"
#include "dem/rigid_motion.hpp"

namespace winnow {

struct TriangleMesh {
  std::string name;
  std::vector<Vec3> vertices;  // three per triangle, at t = 0
  int material = 0;
  RigidMotion motion;
  std::size_t triangle_count() const { return vertices.size() / 3; }
};

// One mesh as the contact kernel sees it.
struct MeshInfo {
  int material = 0;
  int first_triangle = 0, triangle_count = 0;  // its triangles: global indices [first, first + count)
  int first_cell = 0, cell_count = 0;          // its cells in MeshWallsView::cell_key
  Vec3 origin;                         // grid corner, body frame
  double cell = 0.0;                   // cell side
  int dims[3] = {0, 0, 0};
  // Where its grid starts in MeshWallsView::dense_cell, or -1 if the grid is
  // too large to index densely (then a binary search of cell_key).
  std::int64_t dense_first = -1;
  Pose pose;  // body -> world now
  Vec3 velocity, omega;
};

struct MeshWallsView {
  const MeshInfo* meshes = nullptr;
  int mesh_count = 0;
  const Vec3* vertices = nullptr;          // three per triangle, body frame
  const std::uint64_t* cell_key = nullptr; // sorted within each mesh
  const int* cell_start = nullptr;         // triangles of cell c: cell_triangles[cell_start[c] .. cell_start[c+1])
  const int* cell_triangles = nullptr;
  const int* dense_cell = nullptr;         // dense grids: each cell's index in cell_key, or -1 (no triangle)
  double reach = 0.0;                      // largest particle radius the bins allow
};

// Packs a cell's integer coordinates (each < 2^21) into one sort key.
WINNOW_HD_INLINE std::uint64_t mesh_cell_key(int i, int j, int k) {
  return (std::uint64_t(k) << 42) | (std::uint64_t(j) << 21) | std::uint64_t(i);
}

class MeshWalls {
 public:
  MeshWalls() = default;
  // Bins the meshes for spheres of radius up to `reach`. Degenerate
  // (zero-area) triangles are dropped; throws std::invalid_argument for an
  // empty mesh or reach <= 0. Grids of up to `dense_budget` cells in all
  // (4 B each) are indexed densely: the per-step lookup of a sphere's cell
  // is then one load instead of a binary search of the listed cells, which
  // was a third of the particle pass in a hopper and half of it in the
  // coupled cyclone (docs/performance.md, 2026-12-24).
  // Negative: the default, max(kDenseMeshCells, 16 x the triangle lists'
  // entries).
  static constexpr std::int64_t kDenseMeshCells = std::int64_t(1) << 22;
  MeshWalls(const std::vector<TriangleMesh>& meshes, double reach, std::int64_t dense_budget = -1);

  // Places the moving meshes where they are at time t.
  void place(double t);
  bool any_moving() const { return moving_; }
  bool empty() const { return info_.empty(); }
  double reach() const { return reach_; }
  MeshWallsView view() const;

  // Host-side queries (tests, diagnostics, output).
  std::size_t triangle_count(int mesh) const { return std::size_t(tri_count_[std::size_t(mesh)]); }
  std::size_t dropped_triangles() const { return dropped_; }
  // True if mesh m's cells are found by a dense index, not a binary search.
  bool indexed_densely(int mesh) const { return info_[std::size_t(mesh)].dense_first >= 0; }
  // How many triangles a sphere centred at world point x would test in mesh m.
  std::size_t candidates_at(int mesh, Vec3 x) const;
  // True if a sphere at world point x with radius r <= reach() touches any mesh.
  bool touches(Vec3 x, double r) const;
  // The triangles of mesh m where they are now (three vertices each).
  std::vector<Vec3> world_vertices(int mesh) const;
  const std::vector<std::string>& names() const { return names_; }

 private:
  // Index of the cell holding world point x in mesh m's bins, or -1.
  long cell_at(int mesh, Vec3 x) const;
  void bin(const std::vector<Vec3>& vertices, int first_triangle, MeshInfo& info,
           std::vector<std::uint64_t>& keys, std::vector<int>& starts, std::vector<int>& tris) const;

  double reach_ = 0.0;
  bool moving_ = false;
  std::size_t dropped_ = 0;
  std::vector<MeshInfo> info_;
  std::vector<RigidMotion> motion_;
  std::vector<std::string> names_;
  std::vector<int> first_tri_, tri_count_;
  std::vector<Vec3> vertices_host_;
  std::vector<std::uint64_t> keys_host_;
  std::vector<int> starts_host_, tris_host_;
  DeviceArray<MeshInfo> info_device_;
  DeviceArray<Vec3> vertices_;
  DeviceArray<std::uint64_t> cell_key_;
  DeviceArray<int> cell_start_, cell_triangles_, dense_cell_;
};

}  // namespace winnow
