#include "formats/placement_check.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

namespace winnow {

namespace {

bool outside_box(Vec3 x, Vec3 lo, Vec3 hi) {
  return x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z;
}

// The centre on the side of a cylinder or solid box that it does not hold
// (planes and rectangles are two-sided: no wrong side).
bool wrong_side(const Wall& w, Vec3 x) {
  if (w.kind == WallKind::box_obstacle) return !outside_box(x, w.lo, w.hi);
  if (w.kind != WallKind::cylinder) return false;
  const Vec3 rel = x - w.point;
  const double a = dot(rel, w.normal);
  if (w.half_length > 0.0 && std::fabs(a) > w.half_length) return false;  // beyond an open tube's rims
  const double rho = norm(rel - a * w.normal);
  return w.inside ? rho > w.radius : rho < w.radius;
}

struct Tally {
  long count = 0;
  std::size_t first = 0;
  std::string what;
};

}  // namespace

std::vector<std::string> placement_warnings(const DemCase& c) {
  const HostParticles& p = c.particles;
  std::map<int, Tally> by_table;  // ordered by [[wall]] number
  const auto note = [&](int table, std::size_t i, const char* what) {
    Tally& t = by_table[table];
    if (t.count++ == 0) {
      t.first = i;
      t.what = what;
    }
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (const ContainerBox& b : c.containers)
      if (outside_box(p.pos[i], b.lo, b.hi)) note(b.table, i, "outside the box");
    for (std::size_t k = 0; k < c.walls.size() && k < c.wall_table.size(); ++k)
      if (wrong_side(c.walls[k], p.pos[i]))
        note(c.wall_table[k], i,
             c.walls[k].kind == WallKind::box_obstacle ? "inside the solid box"
             : c.walls[k].inside                        ? "outside the cylinder"
                                                        : "inside the cylinder they should surround");
  }
  std::vector<std::string> lines;
  for (const auto& [table, t] : by_table) {
    const Vec3 x = p.pos[t.first];
    lines.push_back(fmt::format("warning: {} of {} particles start {} of [[wall]] #{} (the first, id {}, at ({:.4g}, "
                                "{:.4g}, {:.4g}) m): the wall will not hold them as the case may mean; check the "
                                "positions, the [[lattice]] origin and count, and the wall",
                                t.count, p.size(), t.what, table, p.id[t.first], x.x, x.y, x.z));
  }
  return lines;
}

}  // namespace winnow
