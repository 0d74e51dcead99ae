#pragma once
// Everything of the built-in solver that one step carries to the next,
// copied to the host: what `winnow run` checkpoints so that a coupled run
// resumes bit for bit (formats/fluid_checkpoint.hpp). What a step recomputes
// from these (face coefficients, the explicit fields, the pressure
// correction, the linear solvers' work arrays) is not kept.
#include <array>
#include <vector>

#include "core/vec3.hpp"

namespace winnow::cfd {

struct FlowState {
  double time = 0.0;
  double time_step = 0.0;        // the current step (set_time_step may have changed it)
  double last_step = 0.0;        // the last step's dt (BDF2's ratio)
  bool has_history = false;      // a step was taken: level n - 1 exists
  bool void_fraction_set = false;
  double gas_volume_rate = 0.0;  // of the last step
  std::vector<double> eps, eps_old, eps_old2, pressure, beta;  // per cell
  std::vector<Vec3> source, u_star;                           // per cell
  // Per velocity component, on its faces: the velocity, the volume fluxes,
  // and BDF2's level n - 1 of both.
  std::array<std::vector<double>, 3> u, flux, u_old2, flux_old2;
};

}  // namespace winnow::cfd
