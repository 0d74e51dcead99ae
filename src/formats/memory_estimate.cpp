#include "formats/memory_estimate.hpp"

#include <fmt/format.h>

#include "core/machine_memory.hpp"

namespace winnow {

void check_spheres_fit(const TableReader& r, const char* key, double spheres) {
  const std::string s = memory_shortfall(spheres * kBytesPerSphere,
                                         "about 1.9 kB per sphere, as measured: docs/performance.md");
  if (!s.empty()) r.fail(key, fmt::format("makes {:.4g} spheres in all, which {}", spheres, s));
}

void check_cells_fit(const TableReader& r, const char* key, double cells) {
  const std::string s =
      memory_shortfall(cells * kBytesPerCell, "about 1.5 kB per cell, as measured: docs/performance.md");
  if (!s.empty()) r.fail(key, fmt::format("makes {:.4g} cells, which {}", cells, s));
}

}  // namespace winnow
