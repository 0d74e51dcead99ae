#pragma once
// Outlets: regions where particles leave the simulation. A particle whose
// centre enters an outlet box, or passes an outlet plane (to the side its
// normal points to), is removed at once and counted, with its mass, against
// that outlet.
#include <vector>

#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

enum class OutletKind : int { box = 0, plane = 1 };

struct Outlet {
  OutletKind kind = OutletKind::box;
  Vec3 lo, hi;          // box
  Vec3 point, normal;   // plane (unit normal, pointing out of the domain)
};

WINNOW_HD_INLINE bool in_outlet(const Outlet& o, Vec3 x) {
  if (o.kind == OutletKind::plane) return dot(x - o.point, o.normal) > 0.0;
  return x.x >= o.lo.x && x.x <= o.hi.x && x.y >= o.lo.y && x.y <= o.hi.y && x.z >= o.lo.z && x.z <= o.hi.z;
}

// What each outlet has taken since the start of the run.
struct OutletTotals {
  std::vector<long> count;
  std::vector<double> mass;
};

}  // namespace winnow
