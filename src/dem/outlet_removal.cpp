#include "dem/outlet_removal.hpp"

#include "core/parallel_for.hpp"

namespace winnow {

void flag_outlet_particles(Particles& p, const DeviceArray<Outlet>& outlets, DeviceArray<std::uint8_t>& flags,
                           DeviceFlag& any) {
  flags.resize(p.size());
  const Vec3* pos = p.pos.data();
  const Outlet* o = outlets.data();
  const int n_outlets = int(outlets.size());
  std::uint8_t* f = flags.data();
  int* hit = any.data();
  parallel_for(p.size(), [=] WINNOW_HD(std::size_t i) {
    std::uint8_t k = 0;
    for (int q = 0; q < n_outlets && k == 0; ++q)
      if (in_outlet(o[q], pos[i])) k = std::uint8_t(q + 1);
    f[i] = k;
    if (k) raise_flag(hit);
  });
}

}  // namespace winnow
