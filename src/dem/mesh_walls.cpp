#include "dem/mesh_walls.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "dem/triangle_geometry.hpp"

namespace winnow {

namespace {

constexpr int kMaxCellsPerAxis = 1 << 21;  // mesh_cell_key packs 21 bits per axis
// Each cell of the meshes that fit `budget` cells in all gets its index in
// the sorted key list (or -1); the others keep dense_first = -1.
std::vector<int> dense_cell_index(std::vector<MeshInfo>& info, const std::vector<std::uint64_t>& keys,
                                  std::int64_t budget) {
  std::vector<int> dense;
  for (MeshInfo& m : info) {
    const std::int64_t cells = std::int64_t(m.dims[0]) * m.dims[1] * m.dims[2];
    if (std::int64_t(dense.size()) + cells > budget) continue;
    m.dense_first = std::int64_t(dense.size());
    dense.resize(dense.size() + std::size_t(cells), -1);
    for (int c = m.first_cell; c < m.first_cell + m.cell_count; ++c) {
      const std::uint64_t k = keys[std::size_t(c)], mask = (std::uint64_t(1) << 21) - 1;
      const std::int64_t i = std::int64_t(k & mask), j = std::int64_t(k >> 21 & mask), z = std::int64_t(k >> 42);
      dense[std::size_t(m.dense_first + (z * m.dims[1] + j) * m.dims[0] + i)] = c;
    }
  }
  return dense;
}

double triangle_area(Vec3 a, Vec3 b, Vec3 c) { return 0.5 * norm(cross(b - a, c - a)); }

// Keeps the triangles of non-zero area (relative to their longest edge).
std::vector<Vec3> drop_degenerate(const std::vector<Vec3>& v, std::size_t& dropped) {
  std::vector<Vec3> kept;
  kept.reserve(v.size());
  for (std::size_t t = 0; t + 2 < v.size(); t += 3) {
    const double edge = std::fmax(norm(v[t + 1] - v[t]), std::fmax(norm(v[t + 2] - v[t + 1]), norm(v[t] - v[t + 2])));
    if (!(triangle_area(v[t], v[t + 1], v[t + 2]) > 1e-12 * edge * edge)) {
      ++dropped;
      continue;
    }
    kept.insert(kept.end(), {v[t], v[t + 1], v[t + 2]});
  }
  return kept;
}

}  // namespace

MeshWalls::MeshWalls(const std::vector<TriangleMesh>& meshes, double reach, std::int64_t dense_budget)
    : reach_(reach) {
  if (!(reach > 0.0)) throw std::invalid_argument("mesh walls need a positive particle radius to bin for");
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = meshes[m];
    const std::vector<Vec3> v = drop_degenerate(mesh.vertices, dropped_);
    if (v.empty()) throw std::invalid_argument(fmt::format("mesh \"{}\" has no triangles of non-zero area", mesh.name));
    MeshInfo info;
    info.material = mesh.material;
    info.velocity = mesh.motion.velocity;
    info.omega = mesh.motion.omega;
    info.pose = pose_at(mesh.motion, 0.0);
    first_tri_.push_back(int(vertices_host_.size() / 3));
    tri_count_.push_back(int(v.size() / 3));
    info.first_triangle = first_tri_.back();
    info.triangle_count = tri_count_.back();
    bin(v, first_tri_.back(), info, keys_host_, starts_host_, tris_host_);
    vertices_host_.insert(vertices_host_.end(), v.begin(), v.end());
    info_.push_back(info);
    motion_.push_back(mesh.motion);
    names_.push_back(mesh.name);
    moving_ = moving_ || mesh.motion.moves();
  }
  starts_host_.push_back(int(tris_host_.size()));
  // The default budget: 4 Mi cells (16 MB), or up to 16 times the
  // triangle lists' own entries (4 B each), so the index costs at most
  // that multiple of what the lists already hold.
  if (dense_budget < 0) dense_budget = std::max(kDenseMeshCells, 16 * std::int64_t(tris_host_.size()));
  dense_cell_.assign(dense_cell_index(info_, keys_host_, dense_budget));
  info_device_.assign(info_);
  vertices_.assign(vertices_host_);
  cell_key_.assign(keys_host_);
  cell_start_.assign(starts_host_);
  cell_triangles_.assign(tris_host_);
}

// Lists each triangle in every cell whose centre lies within reach plus the
// cell's half diagonal of it: any sphere of radius <= reach centred in the
// cell that touches the triangle passes this test.
void MeshWalls::bin(const std::vector<Vec3>& v, int first_triangle, MeshInfo& info, std::vector<std::uint64_t>& keys,
                    std::vector<int>& starts, std::vector<int>& tris) const {
  Vec3 lo = v[0], hi = v[0];
  for (const Vec3& p : v) {
    lo = {std::fmin(lo.x, p.x), std::fmin(lo.y, p.y), std::fmin(lo.z, p.z)};
    hi = {std::fmax(hi.x, p.x), std::fmax(hi.y, p.y), std::fmax(hi.z, p.z)};
  }
  const Vec3 pad{reach_, reach_, reach_};
  info.origin = lo - pad;
  const Vec3 extent = hi - lo + 2.0 * pad;
  const double longest = std::fmax(extent.x, std::fmax(extent.y, extent.z));
  info.cell = std::fmax(2.0 * reach_, 1.0001 * longest / (kMaxCellsPerAxis - 1));
  const double e[3] = {extent.x, extent.y, extent.z};
  for (int d = 0; d < 3; ++d) info.dims[d] = std::max(1, int(std::ceil(e[d] / info.cell)));
  const double half_diagonal = 0.5 * std::sqrt(3.0) * info.cell;
  std::vector<std::pair<std::uint64_t, int>> entries;
  for (std::size_t t = 0; t < v.size() / 3; ++t) {
    const Vec3 a = v[3 * t], b = v[3 * t + 1], c = v[3 * t + 2];
    const Vec3 tlo{std::fmin(a.x, std::fmin(b.x, c.x)), std::fmin(a.y, std::fmin(b.y, c.y)),
                   std::fmin(a.z, std::fmin(b.z, c.z))};
    const Vec3 thi{std::fmax(a.x, std::fmax(b.x, c.x)), std::fmax(a.y, std::fmax(b.y, c.y)),
                   std::fmax(a.z, std::fmax(b.z, c.z))};
    int i0[3], i1[3];
    const double l[3] = {tlo.x - reach_ - info.origin.x, tlo.y - reach_ - info.origin.y, tlo.z - reach_ - info.origin.z};
    const double h[3] = {thi.x + reach_ - info.origin.x, thi.y + reach_ - info.origin.y, thi.z + reach_ - info.origin.z};
    for (int d = 0; d < 3; ++d) {
      i0[d] = std::clamp(int(std::floor(l[d] / info.cell)), 0, info.dims[d] - 1);
      i1[d] = std::clamp(int(std::floor(h[d] / info.cell)), 0, info.dims[d] - 1);
    }
    for (int k = i0[2]; k <= i1[2]; ++k)
      for (int j = i0[1]; j <= i1[1]; ++j)
        for (int i = i0[0]; i <= i1[0]; ++i) {
          const Vec3 centre = info.origin + info.cell * Vec3{i + 0.5, j + 0.5, k + 0.5};
          const Vec3 q = closest_point_on_triangle(centre, a, b, c).point;
          if (norm(q - centre) <= reach_ + half_diagonal) entries.push_back({mesh_cell_key(i, j, k), first_triangle + int(t)});
        }
  }
  std::sort(entries.begin(), entries.end());
  info.first_cell = int(keys.size());
  for (std::size_t e = 0; e < entries.size(); ++e) {
    if (e == 0 || entries[e].first != entries[e - 1].first) {
      keys.push_back(entries[e].first);
      starts.push_back(int(tris.size()));
    }
    tris.push_back(entries[e].second);
  }
  info.cell_count = int(keys.size()) - info.first_cell;
}

void MeshWalls::place(double t) {
  if (!moving_) return;
  for (std::size_t m = 0; m < info_.size(); ++m) info_[m].pose = pose_at(motion_[m], t);
  info_device_.assign(info_);
}

MeshWallsView MeshWalls::view() const {
  return {info_device_.data(), int(info_.size()), vertices_.data(),   cell_key_.data(),
          cell_start_.data(),  cell_triangles_.data(), dense_cell_.data(), reach_};
}

long MeshWalls::cell_at(int mesh, Vec3 x) const {
  const MeshInfo& info = info_[std::size_t(mesh)];
  const Vec3 rel = info.pose.to_body(x) - info.origin;
  const double r[3] = {rel.x, rel.y, rel.z};
  int c[3];
  for (int d = 0; d < 3; ++d) {
    const double f = std::floor(r[d] / info.cell);
    if (f < 0.0 || f >= info.dims[d]) return -1;
    c[d] = int(f);
  }
  const auto first = keys_host_.begin() + info.first_cell, last = first + info.cell_count;
  const auto it = std::lower_bound(first, last, mesh_cell_key(c[0], c[1], c[2]));
  if (it == last || *it != mesh_cell_key(c[0], c[1], c[2])) return -1;
  return long(it - keys_host_.begin());
}

std::size_t MeshWalls::candidates_at(int mesh, Vec3 x) const {
  const long cell = cell_at(mesh, x);
  return cell < 0 ? 0 : std::size_t(starts_host_[std::size_t(cell) + 1] - starts_host_[std::size_t(cell)]);
}

bool MeshWalls::touches(Vec3 x, double r) const {
  for (std::size_t m = 0; m < info_.size(); ++m) {
    const long cell = cell_at(int(m), x);
    if (cell < 0) continue;
    const Vec3 xb = info_[m].pose.to_body(x);
    for (int q = starts_host_[std::size_t(cell)]; q < starts_host_[std::size_t(cell) + 1]; ++q) {
      const Vec3* v = vertices_host_.data() + 3 * std::size_t(tris_host_[std::size_t(q)]);
      if (norm2(closest_point_on_triangle(xb, v[0], v[1], v[2]).point - xb) < r * r) return true;
    }
  }
  return false;
}

std::vector<Vec3> MeshWalls::world_vertices(int mesh) const {
  const MeshInfo& info = info_[std::size_t(mesh)];
  const std::size_t first = 3 * std::size_t(first_tri_[std::size_t(mesh)]);
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < 3 * std::size_t(tri_count_[std::size_t(mesh)]); ++k)
    out.push_back(info.pose.to_world(vertices_host_[first + k]));
  return out;
}

}  // namespace winnow
