#pragma once
// The memory a case will need, estimated from measured costs before
// anything is allocated, so that `count = [100000, 100000, 100000]` or
// `cells = [100000, 100000, 100000]` is refused at once with the key, the
// estimate and the machine's memory, not ended by std::bad_alloc minutes in.
#include "formats/toml_reader.hpp"

namespace winnow {

// The DEM's peak at 1.32 M spheres: 1,856 B per sphere (docs/performance.md,
// 2026-12-21, "where a large bed's memory goes"), rounded up.
constexpr double kBytesPerSphere = 1900.0;
// `winnow run`'s CFD process at 1,048,576 cells: 1.53 GB, 1,460 B per cell
// (docs/performance.md, issue 15's scale study), rounded up.
constexpr double kBytesPerCell = 1500.0;

// Fail at `key` of `r` unless `spheres` (the case's total so far) fit.
void check_spheres_fit(const TableReader& r, const char* key, double spheres);
// Fail at `key` of `r` unless a grid of `cells` fits.
void check_cells_fit(const TableReader& r, const char* key, double cells);

}  // namespace winnow
