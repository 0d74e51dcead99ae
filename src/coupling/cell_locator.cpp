#include "coupling/cell_locator.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace winnow {

namespace {

struct TreeBuilder {
  const std::vector<Vec3>& centres;
  std::vector<int> order;
  std::vector<unsigned char> axis;

  // Median split of order[lo, hi) on the axis of largest extent.
  void build(int lo, int hi) {
    if (hi - lo <= 0) return;
    Vec3 a = centres[std::size_t(order[std::size_t(lo)])], b = a;
    for (int k = lo; k < hi; ++k) {
      const Vec3 p = centres[std::size_t(order[std::size_t(k)])];
      a = {std::fmin(a.x, p.x), std::fmin(a.y, p.y), std::fmin(a.z, p.z)};
      b = {std::fmax(b.x, p.x), std::fmax(b.y, p.y), std::fmax(b.z, p.z)};
    }
    const Vec3 e = b - a;
    const int ax = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const int m = (lo + hi) / 2;
    // Ties broken by cell index, so the tree does not depend on the sort's whims.
    std::nth_element(order.begin() + lo, order.begin() + m, order.begin() + hi, [&](int i, int j) {
      const double vi = axis_value(centres[std::size_t(i)], ax), vj = axis_value(centres[std::size_t(j)], ax);
      return vi < vj || (vi == vj && i < j);
    });
    axis[std::size_t(m)] = static_cast<unsigned char>(ax);
    build(lo, m);
    build(m + 1, hi);
  }
};

}  // namespace

CellLocator::CellLocator(const std::vector<Vec3>& centres) {
  if (centres.empty()) throw std::invalid_argument("the fluid mesh has no cells");
  for (std::size_t c = 0; c < centres.size(); ++c)
    if (!std::isfinite(centres[c].x) || !std::isfinite(centres[c].y) || !std::isfinite(centres[c].z))
      throw std::invalid_argument(fmt::format("the centre of fluid cell {} is not finite", c));
  TreeBuilder t{centres, std::vector<int>(centres.size()), std::vector<unsigned char>(centres.size(), 0)};
  for (std::size_t c = 0; c < centres.size(); ++c) t.order[c] = int(c);
  t.build(0, int(centres.size()));
  std::vector<Vec3> points(centres.size());
  for (std::size_t k = 0; k < centres.size(); ++k) points[k] = centres[std::size_t(t.order[k])];
  points_.assign(points);
  cell_.assign(t.order);
  axis_.assign(t.axis);
  points_host_ = std::move(points);
  cell_host_ = std::move(t.order);
  axis_host_ = std::move(t.axis);
  clear2_host_.assign(centres.size(), 0.0);  // a lone cell: no shortcut
  const CellLocatorView tree = host_view();
  if (centres.size() > 1)
    for (std::size_t c = 0; c < centres.size(); ++c) {
      const NearestCell other = nearest_cell(tree, centres[c], -1, {}, int(c));
      // Slightly inside the inscribed ball, so rounding in |q - x_c|^2 can
      // never admit a point that is in fact nearer to the other centre.
      clear2_host_[c] = 0.25 * other.distance2 * (1.0 - 1e-9);
    }
  clear2_.assign(clear2_host_);
  build_neighbour_lists(centres);
}

// Each cell's kNeighbourCells nearest others, by the same squared distance
// the queries compute (norm2(x_p - x_c)), gathered from the tree within a
// radius that grows until it holds one more than the list (whose distance
// is the list's reach). Every list has the same length, so the cells are
// independent: they are filled in parallel, each into its own slice.
void CellLocator::build_neighbour_lists(const std::vector<Vec3>& centres) {
  const std::size_t n = centres.size();
  const std::size_t want = std::min<std::size_t>(std::size_t(kNeighbourCells), n - 1);
  const CellLocatorView tree = tree_only_host_view();
  near_cell_host_.assign(n * want, 0);
  near_reach2_host_.assign(n, INFINITY);
  const std::int64_t count = std::int64_t(n);
#pragma omp parallel
  {
    std::vector<std::pair<double, int>> found;
#pragma omp for schedule(dynamic, 256)
    for (std::int64_t ci = 0; ci < count; ++ci) {
      const std::size_t c = std::size_t(ci);
      const Vec3 xc = centres[c];
      // 2.1 times the nearest distance (clear2 is a quarter of its square)
      // holds a cubic cell's 26 neighbours and the next; otherwise it grows.
      double r2 = 4.41 * 4.0 * clear2_host_[c];
      if (!(r2 > 0.0)) r2 = 1e-300;
      for (;;) {
        found.clear();
        for_each_cell_within(tree, xc, r2, [&](int other, double) {
          if (std::size_t(other) != c) found.push_back({norm2(centres[std::size_t(other)] - xc), other});
        });
        std::sort(found.begin(), found.end());
        // Decided when the one after the list lies well inside the radius (a
        // centre outside it, by the tree's rounding, is then farther still),
        // or when every other cell was found.
        if (found.size() == n - 1 || (found.size() > want && found[want].first < r2 * (1.0 - 1e-9))) break;
        r2 *= 2.0;
      }
      for (std::size_t k = 0; k < want; ++k) near_cell_host_[c * want + k] = found[k].second;
      if (found.size() > want) near_reach2_host_[c] = found[want].first;
    }
  }
  near_count_ = int(want);
  near_cell_.assign(near_cell_host_);
  near_reach2_.assign(near_reach2_host_);
  centre_.assign(centres);
  std::vector<int>().swap(near_cell_host_);
  std::vector<double>().swap(near_reach2_host_);
}

void CellLocator::download_neighbour_lists() const {
  if (!centre_host_.empty() || centre_.size() == 0) return;
  near_cell_.copy_to_host(near_cell_host_);
  near_reach2_.copy_to_host(near_reach2_host_);
  centre_.copy_to_host(centre_host_);
}

}  // namespace winnow
