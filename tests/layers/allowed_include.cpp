// Compiled in winnow_dem's include roots: a layer's own headers and those
// of the layers below it (core) are found. The control for
// upward_include.cpp and cfd_includes_dem.cpp, which must fail only because
// their header is out of reach.
#include "core/vec3.hpp"
#include "dem/material.hpp"

int layer_probe_allowed() { return 0; }
