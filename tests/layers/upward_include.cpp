// Compiled in winnow_dem's include roots: the coupling sits above the DEM,
// so this include must not compile (tests/layers/CMakeLists.txt).
#include "core/vec3.hpp"
#include "coupling/drag_law.hpp"

int layer_probe_upward() { return 0; }
