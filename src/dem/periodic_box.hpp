#pragma once
// Periodic boundaries: on a periodic axis the domain [lo, hi) repeats, a
// particle leaving through one face re-enters through the other, and
// distances are taken to the nearest image. Contacts are found and kept
// across the faces (their springs belong to the pair, not to a position).
#include "core/exact_math.hpp"
#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

struct PeriodicBox {
  bool periodic[3] = {false, false, false};
  Vec3 lo, hi;

  WINNOW_HD bool any() const { return periodic[0] || periodic[1] || periodic[2]; }

  // d minus the whole periods that bring it nearest to zero. Odd in d
  // (round() is symmetric), so the image seen from j is exactly -d. The
  // product is rounded on its own (core/exact_math.hpp): the neighbour
  // search's count and fill passes, and a GPU and a CPU, get the same image.
  WINNOW_HD Vec3 minimum_image(Vec3 d) const {
    if (periodic[0]) d.x -= exact_mul(hi.x - lo.x, round(d.x / (hi.x - lo.x)));
    if (periodic[1]) d.y -= exact_mul(hi.y - lo.y, round(d.y / (hi.y - lo.y)));
    if (periodic[2]) d.z -= exact_mul(hi.z - lo.z, round(d.z / (hi.z - lo.z)));
    return d;
  }

  // x moved back into [lo, hi) on the periodic axes.
  WINNOW_HD Vec3 wrap(Vec3 x) const {
    if (periodic[0]) x.x = wrap_one(x.x, lo.x, hi.x);
    if (periodic[1]) x.y = wrap_one(x.y, lo.y, hi.y);
    if (periodic[2]) x.z = wrap_one(x.z, lo.z, hi.z);
    return x;
  }

  WINNOW_HD static double wrap_one(double x, double lo, double hi) {
    const double l = hi - lo;
    if (x < lo || x >= hi) x -= l * floor((x - lo) / l);
    return x < hi ? x : lo;  // guards x == hi after rounding
  }
};

}  // namespace winnow
