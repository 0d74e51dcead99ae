#pragma once
// Checkpoints: the whole evolving DEM state in one binary file, written
// atomically (temporary file, fsync, rename) with a format version and a
// checksum; reading refuses a foreign, newer, truncated or corrupt file with
// a message that says which. Format: docs/checkpoint-format.md.
#include <cstdio>
#include <stdexcept>
#include <string>

#include "dem/dem_state.hpp"
#include "dem/dem_state_view.hpp"
#include "formats/section_file.hpp"  // CheckpointError, fnv1a64

namespace winnow {

constexpr unsigned checkpoint_format_version = 2;  // 2: mesh-contact slots

// With `log`, a checkpoint of more than 256 MB says so as it goes (a
// progress line every 2 s, then its size, time and rate).
void write_checkpoint(const std::string& path, const DemState& state, std::FILE* log = nullptr);
// The same file, streamed from a running system's arrays
// (DemSystem::state_view), one 64 MB chunk of host memory at a time.
void write_checkpoint(const std::string& path, const DemStateView& state, std::FILE* log = nullptr);
DemState read_checkpoint(const std::string& path);
// Only the spheres' positions, velocities, spins, radii, materials and ids
// (the checksum still covers the whole file): what a case that starts from
// a settled bed needs, without its contact history in memory.
HostParticles read_checkpoint_spheres(const std::string& path);


}  // namespace winnow
