#pragma once
// Finds each particle's host cell: the CFD cell whose centre is nearest
// (He et al. 2020, section 2.2.2). Cells are an unstructured list of centres;
// nothing assumes a Cartesian mesh.
//
// The paper bins the centres into a uniform grid of the largest coupling
// length L = (6V/pi)^(1/3) (Eq. 8) and scans the 27 bins around a particle.
// On a graded mesh (boundary-layer cells 10x smaller than the largest) one
// such bin holds ~1000 small cells, so a particle there tests ~27,000
// centres. Here the centres go into a balanced k-d tree instead (built once
// on the host for a fixed mesh, again if the mesh changes), whose nearest-
// centre query visits O(log N) nodes whatever the grading; the test suite
// measures both (tests/test_cell_locator.cpp).
#include <vector>

#include "core/device_array.hpp"
#include "core/exact_math.hpp"
#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

// The tree in implicit form: node m of index range [lo, hi) is the centre
// at position m = (lo + hi) / 2 of `points`, splitting on axis[m]; its
// children are [lo, m) and [m + 1, hi).
struct CellLocatorView {
  const Vec3* points = nullptr;   // centres in tree order
  const int* cell = nullptr;      // original cell index of each tree position
  const unsigned char* axis = nullptr;
  int count = 0;
  // Per cell (original index): a quarter of the squared distance to the
  // nearest other centre. A point q with |q - x_c|^2 < clear2[c] is nearer
  // to x_c than to any other centre (it lies inside the ball inscribed in
  // c's Voronoi cell), so c is its host without a search. nullptr: unused.
  const double* clear2 = nullptr;
  // Per cell (original index): the near_count (kNeighbourCells, or every
  // other cell of a smaller mesh) other cells nearest to its centre,
  // near_cell[c near_count .. (c + 1) near_count), sorted by their squared
  // distance norm2(x_p - x_c) from it; every centre not in the list is at
  // least near_reach2[c] from it. `centre`: the centres by original index.
  // near_cell nullptr: no lists (the tree alone decides).
  int near_count = 0;
  const int* near_cell = nullptr;
  const double* near_reach2 = nullptr;
  const Vec3* centre = nullptr;
};

// The neighbour lists' length: the 26 cells around a cell of a Cartesian
// mesh, enough to decide a particle that stays near its host (below).
constexpr int kNeighbourCells = 26;

// Relative margin on the triangle-inequality bounds below, far above the
// rounding of the few operations they are computed with.
constexpr double kBoundMargin = 1e-12;

struct NearestCell {
  int cell = -1;
  double distance2 = 0.0;
  int visited = 0;  // nodes whose centre was tested (the search cost)
};

WINNOW_HD_INLINE double axis_value(Vec3 v, int a) { return a == 0 ? v.x : (a == 1 ? v.y : v.z); }

// Improves `best` (the guess g, at its distance) from g's neighbour list
// and returns true when that decides the nearest centre to q. Any centre p
// strictly nearer to q than the best so far (distance b) has
// |x_p - x_g| <= |x_p - q| + |q - x_g| < b + d, d = |q - x_g| (triangle
// inequality): so the sorted list is scanned until a neighbour lies beyond
// d + b, and decides if d + b stays within the list's reach. A particle
// that has moved into a neighbouring cell since its last search is found
// so, a few neighbours in; one that has jumped farther goes to the tree
// (false). Ties aside (equidistant centres), the answer is the tree's.
WINNOW_HD_INLINE bool nearest_among_neighbours(const CellLocatorView& t, Vec3 q, int guess, Vec3 guess_centre,
                                               NearestCell& best) {
  if (!t.near_cell) return false;
  const double d = sqrt(best.distance2);
  double reach = (d + d) * (1.0 + kBoundMargin);
  for (int k = guess * t.near_count; k < (guess + 1) * t.near_count; ++k) {
    const int c = t.near_cell[k];
    const Vec3 p = t.centre[c];
    if (norm2(p - guess_centre) > reach * reach) return true;  // it and all after it are too far
    const double d2 = norm2(q - p);
    ++best.visited;
    if (d2 < best.distance2 || (d2 == best.distance2 && c < best.cell)) {
      best.distance2 = d2;
      best.cell = c;
      reach = (d + sqrt(d2)) * (1.0 + kBoundMargin);
    }
  }
  return reach * reach <= t.near_reach2[guess];
}

// Calls visit(cell, d2) for every centre p with d2 = exact_distance2(q, p)
// < r2 (the test of for_each_cell_within), from the neighbour list of
// `host` (a cell near q, usually q's nearest): every such p lies within
// r + |q - x_host| of x_host (triangle inequality). Returns false, having
// visited nothing, when the list does not reach that far (then the tree
// must search). The visiting order is the host, then its list's.
template <class Visit>
WINNOW_HD_INLINE bool for_each_cell_within_from(const CellLocatorView& t, Vec3 q, double r2, int host, Visit&& visit) {
  if (!t.near_cell || host < 0) return false;
  const Vec3 xh = t.centre[host];
  const double reach = (sqrt(r2) + sqrt(norm2(q - xh))) * (1.0 + kBoundMargin);
  const double reach2 = reach * reach;
  if (!(reach2 <= t.near_reach2[host])) return false;
  const double dh = exact_distance2(q, xh);
  if (dh < r2) visit(host, dh);
  for (int k = host * t.near_count; k < (host + 1) * t.near_count; ++k) {
    const int c = t.near_cell[k];
    const Vec3 p = t.centre[c];
    if (norm2(p - xh) > reach2) break;  // it and all after it are too far
    const double d2 = exact_distance2(q, p);
    if (d2 < r2) visit(c, d2);
  }
  return true;
}

// Nearest centre to q: depth-first, nearer side first, a far side skipped
// when the splitting plane is farther than the best centre found so far.
// `guess` (a cell index, or -1) with its centre: the particle's previous
// host cell. When q lies inside the ball inscribed in the guess's Voronoi
// cell (clear2) the guess is the answer and the tree is not searched (on a
// cubic mesh that is π/6 of the cells' volume); otherwise it seeds the best
// distance. Any valid guess gives the same answer, ties aside (equidistant
// centres). `exclude` (a cell index, or -1) is never returned.
WINNOW_HD_INLINE NearestCell nearest_cell(const CellLocatorView& t, Vec3 q, int guess = -1, Vec3 guess_centre = {},
                                          int exclude = -1) {
  struct Range {
    int lo, hi;
    double plane2;  // squared distance from q to the plane that bounds this range
  };
  // Descends along the near sides without touching the stack (a push and
  // an immediate pop of the same range would stall on store forwarding);
  // only the far sides wait on it, in the order the recursion would visit them.
  Range stack[64];  // one far side per level: depth <= log2(N) + 1
  int top = 0;
  NearestCell best;
  best.distance2 = 1e300;
  if (guess >= 0) {
    best.cell = guess;
    best.distance2 = norm2(q - guess_centre);
    best.visited = 1;
    if (t.clear2 && best.distance2 < t.clear2[guess]) return best;
    if (nearest_among_neighbours(t, q, guess, guess_centre, best)) return best;
  }
  Range r{0, t.count, 0.0};
  for (;;) {
    while (r.lo < r.hi) {
      const int m = (r.lo + r.hi) / 2;
      const Vec3 p = t.points[m];
      const double d2 = norm2(q - p);
      ++best.visited;
      if (t.cell[m] != exclude && (d2 < best.distance2 || (d2 == best.distance2 && t.cell[m] < best.cell))) {
        best.distance2 = d2;
        best.cell = t.cell[m];
      }
      const int a = t.axis[m];
      const double diff = axis_value(q, a) - axis_value(p, a);
      const double far2 = diff * diff;
      const Range left{r.lo, m, far2}, right{m + 1, r.hi, far2};
      if (far2 < best.distance2) stack[top++] = diff < 0.0 ? right : left;
      r = diff < 0.0 ? left : right;
    }
    while (top > 0 && stack[top - 1].plane2 >= best.distance2) --top;
    if (top == 0) break;
    r = stack[--top];
  }
  return best;
}

// The squared radius m² of a ball around q inside which `host`, q's nearest
// centre at squared distance d1_2, stays the strictly nearest: with d1 =
// |q - x_host| and d2 a lower bound on |q - x_p| for every other centre p,
// a point x with |x - q| < m = (d2 - d1) / 2 has |x - x_host| < d1 + m =
// d2 - m < |x - x_p| (triangle inequality). So a particle that has moved
// less than m since its host was found has the same host, and its search can
// be skipped. d2 comes from the host's neighbour list (sorted by distance
// from x_host, and |q - x_p| >= |x_p - x_host| - d1 bounds the rest of it
// and everything past its reach), or, without lists, from a search that
// excludes the host. 0 when no such ball is known (q equidistant from two
// centres); shrunk by 1e-9 (as clear2) so rounding cannot admit a point
// that is in fact nearer to another centre.
WINNOW_HD_INLINE double nearest_cell_margin2(const CellLocatorView& t, Vec3 q, int host, double d1_2) {
  const double d1 = sqrt(d1_2);
  double d2 = 1e300;
  if (t.near_cell) {
    const Vec3 xh = t.centre[host];
    bool all_listed = true;
    for (int k = host * t.near_count; k < (host + 1) * t.near_count; ++k) {
      const Vec3 p = t.centre[t.near_cell[k]];
      if (sqrt(norm2(p - xh)) - d1 >= d2) {  // it and all after it are at least d2 from q
        all_listed = false;
        break;
      }
      d2 = fmin(d2, sqrt(norm2(q - p)));
    }
    if (all_listed) d2 = fmin(d2, sqrt(t.near_reach2[host]) - d1);  // the centres past the list's reach
  } else {
    d2 = sqrt(nearest_cell(t, q, -1, Vec3{}, host).distance2);
  }
  const double m = 0.5 * (d2 - d1);
  return m > 0.0 ? m * m * (1.0 - 1e-9) : 0.0;
}

// True when q lies inside the ball about `anchor` (radius² margin2, from
// nearest_cell_margin2 there) where the host found at the anchor stays the
// nearest centre: that host is q's, without a search.
WINNOW_HD_INLINE bool inside_host_margin(Vec3 q, Vec3 anchor, double margin2) { return norm2(q - anchor) < margin2; }

// exact_distance2 (core/exact_math.hpp): on the device with explicitly
// rounded operations, so two passes that test the same pair against the
// same radius agree on it bit for bit.

// Calls visit(cell, d2) for every centre p with d2 = exact_distance2(q, p)
// < r2 (strictly), each once, in a fixed depth-first order (the same on
// every run). A subtree is skipped only when the plane that bounds it is at
// a squared distance >= r2, which (rounding being monotone) no centre in it
// can beat, so no centre that passes the test is missed. Returns the number
// of nodes tested.
template <class Visit>
WINNOW_HD_INLINE int for_each_cell_within(const CellLocatorView& t, Vec3 q, double r2, Visit&& visit) {
  struct Range {
    int lo, hi;
    double plane2;
  };
  Range stack[96];  // one pending sibling per level: depth <= log2(N) + 1
  int top = 0, visited = 0;
  if (t.count > 0 && r2 > 0.0) stack[top++] = {0, t.count, 0.0};
  while (top > 0) {
    const Range r = stack[--top];
    if (r.lo >= r.hi || r.plane2 >= r2) continue;
    const int m = (r.lo + r.hi) / 2;
    const Vec3 p = t.points[m];
    const double d2 = exact_distance2(q, p);
    ++visited;
    if (d2 < r2) visit(t.cell[m], d2);
    const int a = t.axis[m];
    const double diff = axis_value(q, a) - axis_value(p, a);
    const double far2 = diff * diff;
    const Range left{r.lo, m, diff < 0.0 ? 0.0 : far2}, right{m + 1, r.hi, diff < 0.0 ? far2 : 0.0};
    if (diff < 0.0) {  // near side on top: searched first
      if (right.plane2 < r2) stack[top++] = right;
      stack[top++] = left;
    } else {
      if (left.plane2 < r2) stack[top++] = left;
      stack[top++] = right;
    }
  }
  return visited;
}

class CellLocator {
 public:
  CellLocator() = default;
  // Builds the tree over the cell centres (throws std::invalid_argument for
  // no cells or a non-finite centre).
  explicit CellLocator(const std::vector<Vec3>& centres);
  CellLocatorView view() const {
    return {points_.data(), cell_.data(),      axis_.data(),        int(cell_.size()), clear2_.data(),
            near_count_,    near_cell_.data(), near_reach2_.data(), centre_.data()};
  }
  // The same tree in host memory, for host-side queries (tests, tools);
  // the first call copies the neighbour lists back from the device (they
  // are not kept twice: 140 MB for a mesh of a million cells).
  CellLocatorView host_view() const {
    download_neighbour_lists();
    return {points_host_.data(), cell_host_.data(),       axis_host_.data(),         int(cell_host_.size()),
            clear2_host_.data(), near_count_,             near_cell_host_.data(),    near_reach2_host_.data(),
            centre_host_.data()};
  }
  // The tree alone (no shortcut, no neighbour lists): what the shortcuts
  // are tested against.
  CellLocatorView tree_only_host_view() const {
    return {points_host_.data(), cell_host_.data(), axis_host_.data(), int(cell_host_.size())};
  }
  std::size_t cell_count() const { return cell_.size(); }
  // The centres by cell index, in device memory (the coupling's one copy).
  const DeviceArray<Vec3>& centres() const { return centre_; }

 private:
  DeviceArray<Vec3> points_;
  DeviceArray<int> cell_;
  DeviceArray<unsigned char> axis_;
  DeviceArray<double> clear2_;
  int near_count_ = 0;
  DeviceArray<int> near_cell_;
  DeviceArray<double> near_reach2_;
  DeviceArray<Vec3> centre_;
  std::vector<double> clear2_host_;
  mutable std::vector<int> near_cell_host_;
  mutable std::vector<double> near_reach2_host_;
  mutable std::vector<Vec3> centre_host_;
  void build_neighbour_lists(const std::vector<Vec3>& centres);
  void download_neighbour_lists() const;
  std::vector<Vec3> points_host_;
  std::vector<int> cell_host_;
  std::vector<unsigned char> axis_host_;
};

}  // namespace winnow
