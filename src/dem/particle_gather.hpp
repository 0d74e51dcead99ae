#pragma once
// Host copies of the few particles host code needs, gathered on the device
// so that only they cross (docs/architecture.md, "Transfer budget"): the
// spheres near an inserter's placement box, and the outlet and mass of
// each sphere an outlet takes. Both keep index order, so host code sees
// them in the order a whole-array download would have listed them.
#include <cstdint>
#include <vector>

#include "core/device_array.hpp"
#include "dem/particles.hpp"

namespace winnow {

// Scratch a gather keeps between calls (no reallocation per insertion).
struct GatherScratch {
  DeviceArray<int> keep, index;
  DeviceArray<Vec3> pos;
  DeviceArray<double> value;
  DeviceArray<std::uint8_t> tag;
};

// The largest radius of all particles (0 for none): one scalar crosses.
double largest_particle_radius(const Particles& p);

// Positions and radii (the rest left empty) of the particles whose centres
// lie in [lo, hi], in index order.
HostParticles particles_in_box(const Particles& p, Vec3 lo, Vec3 hi, GatherScratch& scratch);

// For each particle with flags[i] != 0, in index order: its flag and mass.
void gather_flagged(const Particles& p, const DeviceArray<std::uint8_t>& flags, std::vector<std::uint8_t>& flag_out,
                    std::vector<double>& mass_out, GatherScratch& scratch);

}  // namespace winnow
