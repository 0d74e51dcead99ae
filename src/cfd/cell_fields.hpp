#pragma once
// Cell-centred fields for the DEM side and the per-step diagnostics
// (docs/cfd.md "Fields for the DEM").
#include "cfd/pressure.hpp"
#include "cfd/staggered.hpp"
#include "core/chunked_sums.hpp"
#include "core/mat3.hpp"
#include "core/vec3.hpp"

namespace winnow::cfd {

struct CellFieldInputs {
  GridView g;
  BoundaryView bc;
  const double* u[3] = {};      // face velocities
  const double* flux[3] = {};   // eps_f u A on the faces
  const double* p = nullptr;    // cells
  const double* eps = nullptr;  // cells, new level
  const double* eps_old = nullptr;
  const double* eps_old2 = nullptr;  // BDF2 (cfd/pressure.hpp eps_rate)
  const double* volume = nullptr;
  // Coupled runs (null: none): per cell the particles' explicit force on the
  // gas per volume, the drag coefficient and the velocity it was sent.
  const Vec3* source = nullptr;
  const double* beta = nullptr;
  const Vec3* u_star = nullptr;
  double density = 0.0, dt = 0.0;
  double a0 = 1.0, a1 = -1.0, a2 = 0.0;
  double gravity[3] = {0.0, 0.0, 0.0};
};

// Interstitial velocity at the centres: the mean of each component's two faces.
void cell_velocity(const CellFieldInputs& in, Vec3* out);
// du_i/dx_j (row major): i == j from the cell's own faces; i != j from the
// centred values interpolated to the cell's faces (boundary values at walls
// and inlets, zero gradient at free-slip walls and outlets). cell_u from cell_velocity.
void velocity_gradient(const CellFieldInputs& in, const Vec3* cell_u, Mat3* out);
// The pressure gradient the particles of each cell feel: the mean of the two
// MAC face gradients (p_hi - p_lo)/gap along each axis (at a
// prescribed-velocity face the cell's other face stands in, and an axis of
// one cell between such faces gets the hydrostatic rho g), with the
// particles' part of those faces' gradients (their CVs' mean force over eps,
// face_fields.cpp's weights) replaced by the cell's own: at an edge of a bed
// or a bubble the faces' mean understates the dense cell's gradient, its
// particles then need more drag and the gas gets more momentum than they
// gave (docs/cfd.md, "Momentum bookkeeping"). Without particles (source,
// beta null or zero) it is the plain mean.
void pressure_gradient(const CellFieldInputs& in, Vec3* out);

struct StepDiagnostics {
  double mass_imbalance = 0.0;  // as StepStats::mass_imbalance
  double max_courant = 0.0;
  bool finite = true;           // every velocity, pressure and void fraction finite
};
StepDiagnostics diagnose(const CellFieldInputs& in, ChunkSums& sums);

}  // namespace winnow::cfd
