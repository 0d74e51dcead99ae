#pragma once
// Kernels behind outlets: which particles an outlet takes this step.
#include <cstdint>

#include "core/device_array.hpp"
#include "dem/outlets.hpp"
#include "dem/particles.hpp"

namespace winnow {

// flags[i] = k + 1 if outlet k (the first that does) holds particle i, else 0.
void flag_outlet_particles(Particles& p, const DeviceArray<Outlet>& outlets, DeviceArray<std::uint8_t>& flags);
std::size_t count_flagged(const DeviceArray<std::uint8_t>& flags);

}  // namespace winnow
