#include "dem/mesh_near_triangles.hpp"

#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/device_memory.hpp"
#include "core/parallel_for.hpp"
#include "dem/mesh_contact.hpp"

namespace winnow {

namespace {

// Calls f(t) for each triangle t (global index, ascending) of the meshes
// within r of world point x, found through the grid's cell holding x
// (complete for r up to the grid's reach).
template <class F>
WINNOW_HD_INLINE void for_each_triangle_within(const MeshWallsView& mv, Vec3 x, double r, F&& f) {
  for (int m = 0; m < mv.mesh_count; ++m) {
    const MeshInfo& mesh = mv.meshes[m];
    const Vec3 xb = mesh.pose.to_body(x);
    const int cell = mesh_cell_holding(mv, mesh, xb);
    if (cell < 0) continue;
    for (int q = mv.cell_start[cell]; q < mv.cell_start[cell + 1]; ++q) {
      const int t = mv.cell_triangles[q];
      const Vec3* v = mv.vertices + 3 * std::size_t(t);
      if (norm2(xb - closest_point_on_triangle(xb, v[0], v[1], v[2]).point) < r * r) f(t);
    }
  }
}

// Resizes to n keeping the contents, growing the capacity geometrically (a
// feed appends a few particles every few steps).
void grow_keeping(DeviceArray<int>& a, std::size_t n) {
  if (n > a.capacity()) a.reserve(n > a.capacity() * 3 / 2 ? n : a.capacity() * 3 / 2);
  a.resize(n);
}

int last_of(const DeviceArray<int>& a, std::size_t i) {
  int v = 0;
  copy_device_to_host(&v, a.data() + i, sizeof(int));
  return v;
}

}  // namespace

void MeshNearTriangles::list(const Particles& p, std::size_t first, const MeshWallsView& mv, double skin) {
  const std::size_t n = p.size();
  if (first > 0 && (!listed_ || start_.size() != first + 1))
    throw std::logic_error("MeshNearTriangles::list: appending to lists that do not hold the particles before");
  if (first > n) throw std::invalid_argument("MeshNearTriangles::list: first particle beyond the count");
  const std::size_t added = n - first;
  const int base = first > 0 ? last_of(start_, first) : 0;
  DeviceArray<int> counts(added), offsets(added);
  const Vec3* pos = p.pos.data() + first;
  const double* radius = p.radius.data() + first;
  const MeshWallsView m = mv;
  int* cnt = counts.data();
  // Count, then fill through the same test: the two passes agree exactly.
  parallel_for(added, [=] WINNOW_HD(std::size_t k) {
    int c = 0;
    for_each_triangle_within(m, pos[k], radius[k] + skin, [&](int) { ++c; });
    cnt[k] = c;
  });
  const long long total = base + (long long)exclusive_scan(counts.data(), offsets.data(), added);
  if (total > 2147483647LL) throw std::runtime_error("more than 2^31 particle-triangle entries near the meshes");
  if (first == 0) start_.resize(n + 1); else grow_keeping(start_, n + 1);
  if (first == 0) triangles_.resize(std::size_t(total)); else grow_keeping(triangles_, std::size_t(total));
  int* st = start_.data() + first;
  int* tri = triangles_.data();
  const int* off = offsets.data();
  parallel_for(added, [=] WINNOW_HD(std::size_t k) {
    int w = base + off[k];
    st[k] = w;
    if (cnt[k] > 0) for_each_triangle_within(m, pos[k], radius[k] + skin, [&](int t) { tri[w++] = t; });
  });
  const int end = int(total);
  copy_host_to_device(start_.data() + n, &end, sizeof(int));
  listed_ = true;
}

void MeshNearTriangles::permute(const DeviceArray<int>& order, std::size_t n_keep) {
  if (!listed_) return;
  DeviceArray<int> counts(n_keep), new_start(n_keep + 1);
  const int* o = order.data();
  const int* st = start_.data();
  int* cnt = counts.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) { cnt[k] = st[o[k] + 1] - st[o[k]]; });
  const int total = exclusive_scan(counts.data(), new_start.data(), n_keep);
  copy_host_to_device(new_start.data() + n_keep, &total, sizeof(int));
  DeviceArray<int> moved{std::size_t(total)};
  const int* ns = new_start.data();
  const int* tri = triangles_.data();
  int* to = moved.data();
  parallel_for(n_keep, [=] WINNOW_HD(std::size_t k) {
    for (int q = st[o[k]], w = ns[k]; q < st[o[k] + 1]; ++q, ++w) to[w] = tri[q];
  });
  start_.swap(new_start);
  triangles_.swap(moved);
}

void MeshNearTriangles::clear() {
  listed_ = false;
  start_.release();
  triangles_.release();
}

}  // namespace winnow
