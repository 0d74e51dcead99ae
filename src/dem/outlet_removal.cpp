#include "dem/outlet_removal.hpp"

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"

namespace winnow {

namespace {
struct Flagged {
  const std::uint8_t* flag;
  WINNOW_HD std::size_t operator()(std::size_t i) const { return flag[i] != 0 ? 1u : 0u; }
};
}  // namespace

void flag_outlet_particles(Particles& p, const DeviceArray<Outlet>& outlets, DeviceArray<std::uint8_t>& flags) {
  flags.resize(p.size());
  const Vec3* pos = p.pos.data();
  const Outlet* o = outlets.data();
  const int n_outlets = int(outlets.size());
  std::uint8_t* f = flags.data();
  parallel_for(p.size(), [=] WINNOW_HD(std::size_t i) {
    std::uint8_t k = 0;
    for (int q = 0; q < n_outlets && k == 0; ++q)
      if (in_outlet(o[q], pos[i])) k = std::uint8_t(q + 1);
    f[i] = k;
  });
}

std::size_t count_flagged(const DeviceArray<std::uint8_t>& flags) {
  return transform_reduce_index(flags.size(), Flagged{flags.data()}, std::size_t(0), SumOp{});
}

}  // namespace winnow
