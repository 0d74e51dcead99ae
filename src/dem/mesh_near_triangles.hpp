#pragma once
// The triangles near each particle, listed at each neighbour-list build for
// static meshes: every triangle within the particle's radius plus the skin
// of where it is then. Until the next build a particle moves less than half
// the skin (the list's displacement test), so every triangle it can touch is
// on its list, and the contact kernel tests those instead of looking up its
// cell in the mesh grid at every step: for a sphere away from the meshes that
// is one comparison of two consecutive ints, for one near them a short run
// of triangle indices read in a row instead of the dense cell index's and
// the cell list's dependent loads, which were half of the coupled cyclone's
// particle pass (docs/performance.md, 2026-12-24 and 2026-12-25).
//
// A particle's triangles are in ascending order (mesh by mesh, as the grid's
// cells list them), so the kernel finds the same candidates in the same
// order either way: the same results, bit for bit. The grid must be binned
// for spheres of the largest radius plus the skin (MeshWalls' reach).
// Newcomers (insertion) get their lists where they are; a compaction (an
// outlet) carries the kept particles' lists: each moves less than the skin
// from where it is then before the next build, and its list reaches that far.
#include <cstddef>
#include <vector>

#include "core/device_array.hpp"
#include "core/hd.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/particles.hpp"

namespace winnow {

struct MeshNearTrianglesView {
  const int* start = nullptr;      // particle i's triangles: triangles[start[i] .. start[i + 1]); null: no lists
  const int* triangles = nullptr;
};

class MeshNearTriangles {
 public:
  // Lists the triangles within radius + skin of particles [first, n) of p,
  // where they are now: first = 0 replaces every list; first = the count
  // before an append adds the newcomers' behind the others'.
  void list(const Particles& p, std::size_t first, const MeshWallsView& mv, double skin);
  // Follows a re-sort that keeps the first n_keep particles, new[k] =
  // old[order[k]]: each keeps its list.
  void permute(const DeviceArray<int>& order, std::size_t n_keep);
  // No lists: the kernel looks up the grid until the next list().
  void clear();
  bool listed() const { return listed_; }
  // Particles listed (start_ holds one more entry than that).
  std::size_t particles() const { return start_.empty() ? 0 : start_.size() - 1; }
  std::size_t entries() const { return triangles_.size(); }
  MeshNearTrianglesView view() const {
    return listed_ ? MeshNearTrianglesView{start_.data(), triangles_.data()} : MeshNearTrianglesView{};
  }
  // Host copies (tests).
  std::vector<int> start_host() const { return start_.to_host(); }
  std::vector<int> triangles_host() const { return triangles_.to_host(); }

 private:
  bool listed_ = false;
  DeviceArray<int> start_, triangles_;
};

}  // namespace winnow
