#pragma once
// Sphere contacts with triangle meshes, for the per-particle force kernel.
//
// A sphere resting on a flat mesh is within reach of several triangles: the
// one under its centre (closest point inside the face) and its neighbours
// (closest points on the shared edges and corners). Counting them all would
// multiply the force. A contact is genuine only where the distance to the
// mesh is locally smallest, so, per mesh, with the candidates ordered faces
// first, then edges, then corners, nearest first: face contacts count; an
// edge or corner contact counts only if its closest point lies on no
// triangle earlier in that order (any triangle containing the point is at
// least as close to the centre, so the point is not a local minimum, or is
// one already counted). On a flat or gently curved mesh this leaves exactly
// one contact with the plane's overlap and normal wherever the sphere is,
// including exactly over an edge or a corner shared by six triangles; in a
// concave crease both faces count; over a convex ridge one edge counts.
//
// Springs follow the contact across triangles: a contact takes the history
// of last step's slot on the same triangle, else of the slot on the same
// mesh whose normal is closest (within ~25 degrees), so a sphere rolling
// over a tessellated plane keeps its tangential spring as on the analytic
// plane. As for the analytic walls, R* is the particle radius.
#include "core/hd.hpp"
#include "dem/contact_forces.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/triangle_geometry.hpp"

namespace winnow {

struct MeshCandidate {
  Vec3 point;  // closest point, body frame
  double dist2;
  int triangle;
  int feature;
};

constexpr int kMeshCandidates = 16;

// Inserts c into the list kept sorted by (feature, distance); beyond the
// capacity the last entry falls off.
WINNOW_HD_INLINE void insert_candidate(MeshCandidate* list, int& count, const MeshCandidate& c) {
  int k = count;
  if (count == kMeshCandidates) {
    k = kMeshCandidates - 1;
    const MeshCandidate& last = list[k];
    if (c.feature > last.feature || (c.feature == last.feature && c.dist2 >= last.dist2)) return;
  } else {
    ++count;
  }
  while (k > 0 && (list[k - 1].feature > c.feature || (list[k - 1].feature == c.feature && list[k - 1].dist2 > c.dist2))) {
    list[k] = list[k - 1];
    --k;
  }
  list[k] = c;
}

// The cell of mesh m's grid holding body-frame point xb, or -1 where the
// grid lists no triangle there.
WINNOW_HD_INLINE int mesh_cell_holding(const MeshWallsView& mv, const MeshInfo& mesh, Vec3 xb) {
  const Vec3 rel = xb - mesh.origin;
  const double c[3] = {floor(rel.x / mesh.cell), floor(rel.y / mesh.cell), floor(rel.z / mesh.cell)};
  for (int d = 0; d < 3; ++d)
    if (c[d] < 0.0 || c[d] >= double(mesh.dims[d])) return -1;
  if (mesh.dense_first >= 0)
    return mv.dense_cell[mesh.dense_first + (std::int64_t(c[2]) * mesh.dims[1] + std::int64_t(c[1])) * mesh.dims[0] +
                         std::int64_t(c[0])];
  const std::uint64_t key = mesh_cell_key(int(c[0]), int(c[1]), int(c[2]));
  int lo = mesh.first_cell, hi = mesh.first_cell + mesh.cell_count;  // binary search for the cell
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (mv.cell_key[mid] < key) lo = mid + 1; else hi = mid;
  }
  return lo == mesh.first_cell + mesh.cell_count || mv.cell_key[lo] != key ? -1 : lo;
}

// True if some mesh's grid lists a triangle in the cell holding world point x.
WINNOW_HD_INLINE bool any_triangle_listed_at(const MeshWallsView& mv, Vec3 x) {
  for (int m = 0; m < mv.mesh_count; ++m)
    if (mesh_cell_holding(mv, mv.meshes[m], mv.meshes[m].pose.to_body(x)) >= 0) return true;
  return false;
}

// Adds triangle t to the candidates if it is within r of body-frame point xb.
WINNOW_HD_INLINE void consider_triangle(const MeshWallsView& mv, int t, Vec3 xb, double r, MeshCandidate* list,
                                        int& count) {
  const Vec3* v = mv.vertices + 3 * std::size_t(t);
  const ClosestPoint cp = closest_point_on_triangle(xb, v[0], v[1], v[2]);
  const double d2 = norm2(xb - cp.point);
  if (d2 < r * r && d2 > 0.0) insert_candidate(list, count, {cp.point, d2, t, int(cp.feature)});
}

// Triangles of mesh m within r of body-frame point xb, in candidate order,
// from the grid's cell holding xb (its triangles ascending).
WINNOW_HD_INLINE int gather_mesh_candidates(const MeshWallsView& mv, const MeshInfo& mesh, Vec3 xb, double r,
                                            MeshCandidate* list) {
  const int cell = mesh_cell_holding(mv, mesh, xb);
  if (cell < 0) return 0;
  int count = 0;
  for (int q = mv.cell_start[cell]; q < mv.cell_start[cell + 1]; ++q)
    consider_triangle(mv, mv.cell_triangles[q], xb, r, list, count);
  return count;
}

// A particle's own list of nearby triangles (MeshNearTriangles: global
// indices, ascending, so mesh by mesh), or none (not listed: look up the
// grid). `triangles` may be null when no particle has any.
struct ListedTriangles {
  const int* triangles = nullptr;
  int begin = 0, end = 0;
  bool listed = false;
};

// The same from the particle's list: its triangles of mesh m, from `begin`
// on, which moves past them. The list holds every triangle within r, in the
// grid cell's order, so the candidates are the grid's, in the same order.
WINNOW_HD_INLINE int gather_listed_candidates(const MeshWallsView& mv, const MeshInfo& mesh, ListedTriangles& near,
                                              Vec3 xb, double r, MeshCandidate* list) {
  int count = 0;
  const int last = mesh.first_triangle + mesh.triangle_count;
  for (; near.begin < near.end && near.triangles[near.begin] < last; ++near.begin)
    consider_triangle(mv, near.triangles[near.begin], xb, r, list, count);
  return count;
}

// True if point q (body frame) lies on triangle t, to within tol.
WINNOW_HD_INLINE bool on_triangle(const MeshWallsView& mv, int t, Vec3 q, double tol) {
  const Vec3* v = mv.vertices + 3 * std::size_t(t);
  return norm2(closest_point_on_triangle(q, v[0], v[1], v[2]).point - q) <= tol * tol;
}

// The slot of last step that a contact on (mesh, triangle) with normal n
// continues, or -1. `taken` marks slots already continued this step.
WINNOW_HD_INLINE int matching_slot(const MeshContactSlot* old, int mesh, int triangle, Vec3 n, unsigned taken) {
  int best = -1;
  double best_dot = 0.9;  // cos 25.8 degrees
  for (int s = 0; s < kMeshContactSlots; ++s) {
    if (old[s].mesh != mesh || (taken >> s) & 1u) continue;
    if (old[s].triangle == triangle) return s;
    const double d = dot(old[s].normal, n);
    if (d > best_dot) {
      best_dot = d;
      best = s;
    }
  }
  return best;
}

struct MeshParticle {
  Vec3 pos, vel, omega;
  double radius, mass;
  const PairProperties* props;  // row of the particle's material in the pair table
};

// Adds the forces and torques of all mesh contacts of one particle to f and
// t, and replaces its contact slots by this step's. The slots in use are
// always the first ones (a step fills them from the first), so a sphere
// whose first slot is free had no contact last step; if no mesh lists a
// triangle in its cell either (most spheres, away from the walls), it has
// none now and its slots stay as they are: free. That skips reading and
// rewriting the slots (4 x 80 B) for those spheres, with the same results.
// With a list of the particle's nearby triangles (`near`), an empty list
// says the same, and the candidates come from the list instead of the grid.
WINNOW_HD_INLINE void add_mesh_contacts(const MeshWallsView& mv, MeshContactSlot* slots, const MeshParticle& p,
                                        ListedTriangles near, const ContactSettings& settings, double dt, Vec3& f,
                                        Vec3& t) {
  const bool listed = near.listed;
  if (slots[0].mesh < 0 && (listed ? near.begin == near.end : !any_triangle_listed_at(mv, p.pos))) return;
  MeshContactSlot old[kMeshContactSlots];
  int old_used = 0;
  for (; old_used < kMeshContactSlots && slots[old_used].mesh >= 0; ++old_used) old[old_used] = slots[old_used];
  for (int s = old_used; s < kMeshContactSlots; ++s) old[s] = MeshContactSlot{};
  unsigned taken = 0;
  int used = 0;
  const double tol = 1e-6 * p.radius;
  for (int m = 0; m < mv.mesh_count && used < kMeshContactSlots; ++m) {
    const MeshInfo& mesh = mv.meshes[m];
    const Vec3 xb = mesh.pose.to_body(p.pos);
    MeshCandidate cand[kMeshCandidates];
    const int n_cand = listed ? gather_listed_candidates(mv, mesh, near, xb, p.radius, cand)
                              : gather_mesh_candidates(mv, mesh, xb, p.radius, cand);
    for (int c = 0; c < n_cand && used < kMeshContactSlots; ++c) {
      bool redundant = false;
      if (cand[c].feature != int(TriangleFeature::face))
        for (int a = 0; a < c && !redundant; ++a) redundant = on_triangle(mv, cand[a].triangle, cand[c].point, tol);
      if (redundant) continue;
      const double dist = sqrt(cand[c].dist2);
      const Vec3 n = mesh.pose.rotation * ((1.0 / dist) * (xb - cand[c].point));
      const Vec3 at = p.pos - dist * n;  // contact point on the mesh, world frame
      const int s = matching_slot(old, m, cand[c].triangle, n, taken);
      ContactHistory h = s >= 0 ? old[s].history : ContactHistory{};
      if (s >= 0) taken |= 1u << s;
      const ContactGeometry g = wall_geometry(n, p.radius - dist, p.vel, p.omega, p.radius, p.mass,
                                              rigid_velocity(mesh.velocity, mesh.omega, mesh.pose.pivot, at), mesh.omega);
      const ContactForce cf = contact_force(g, p.props[mesh.material], settings, dt, h);
      f += cf.normal_force + cf.tangential_force;
      t += p.radius * -cross(n, cf.tangential_force) + cf.rolling_torque;
      slots[used++] = MeshContactSlot{m, cand[c].triangle, n, h};
    }
  }
  for (int s = used; s < old_used; ++s) slots[s] = MeshContactSlot{};
}

}  // namespace winnow
