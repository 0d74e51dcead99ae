#pragma once
// Kernels behind outlets: which particles an outlet takes this step.
#include <cstdint>

#include "core/device_array.hpp"
#include "core/device_flag.hpp"
#include "dem/outlets.hpp"
#include "dem/particles.hpp"

namespace winnow {

// flags[i] = k + 1 if outlet k (the first that does) holds particle i, else
// 0; raises `any` if some outlet holds a particle.
void flag_outlet_particles(Particles& p, const DeviceArray<Outlet>& outlets, DeviceArray<std::uint8_t>& flags,
                           DeviceFlag& any);

}  // namespace winnow
