#pragma once
// What a CFD code hands the DEM side (DESIGN.md, "The coupling contract"):
// once, the cells (centre and volume of each, an unstructured list); every
// CFD step, per cell the fluid velocity, its gradient and the pressure
// gradient, with the fluid's density and viscosity.
#include <string>
#include <vector>

#include "core/mat3.hpp"
#include "core/vec3.hpp"

namespace winnow {

struct FluidMesh {
  std::vector<Vec3> centres;
  std::vector<double> volumes;  // m^3, > 0
  std::size_t size() const { return centres.size(); }
};

struct FluidState {
  std::vector<Vec3> velocity;  // m/s, interstitial gas velocity u
  // Row-major Jacobian, velocity_gradient[c].m[3 i + j] = du_i/dx_j (note:
  // OpenFOAM's fvc::grad(U) is the transpose, T_ij = dU_j/dx_i).
  std::vector<Mat3> velocity_gradient;
  std::vector<Vec3> pressure_gradient;  // Pa/m, of the pressure shared by both phases
  double density = 0.0;                 // kg/m^3
  double viscosity = 0.0;               // Pa s, dynamic
};

// Throws std::invalid_argument naming the first bad cell or value (sizes,
// non-positive volumes, non-finite numbers).
void check_fluid_mesh(const FluidMesh& mesh);
void check_fluid_state(const FluidState& state, std::size_t cells);

// Device view of the per-cell fields.
struct FluidFieldView {
  const Vec3* centre = nullptr;
  const Vec3* velocity = nullptr;
  const Mat3* velocity_gradient = nullptr;
  const Vec3* pressure_gradient = nullptr;
  double density = 0.0, viscosity = 0.0;
};

}  // namespace winnow
