// Compiled in winnow_cfd's include roots: the fluid solver knows nothing of
// particles, so this include must not compile (tests/layers/CMakeLists.txt).
#include "core/vec3.hpp"
#include "dem/material.hpp"

int layer_probe_cfd() { return 0; }
