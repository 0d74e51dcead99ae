#pragma once
// Builders for coupling tests: fluid meshes handed over as plain cell lists
// (the coupling never knows they are Cartesian).
#include "coupling/fluid_field.hpp"

namespace winnow::test {

// nx x ny x nz cubic cells of side h tiling [0, nx h) x [0, ny h) x [0, nz h).
inline FluidMesh uniform_box_mesh(int nx, int ny, int nz, double h) {
  FluidMesh m;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        m.centres.push_back({(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h});
        m.volumes.push_back(h * h * h);
      }
  return m;
}

}  // namespace winnow::test
