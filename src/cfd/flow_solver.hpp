#pragma once
// Winnow's built-in CFD solver: the volume-averaged gas equations of He et
// al. (2020) Eqs. 1-2 (model A) on a Cartesian, optionally stretched,
// staggered grid, advanced by an incremental projection method with the
// particle drag implicit (docs/cfd.md). Host-side interface; every loop runs
// through the portable layer (core/parallel_for.hpp) in the .cpp files.
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "cfd/boundary.hpp"
#include "cfd/flow_state.hpp"
#include "cfd/grid.hpp"
#include "cfd/settings.hpp"
#include "core/device_array.hpp"
#include "core/mat3.hpp"
#include "core/vec3.hpp"

namespace winnow {
class ChunkSums;  // core/chunked_sums.hpp
}  // namespace winnow

namespace winnow::cfd {

class Mesh;
class Stencil;
class Preconditioner;
struct CellFieldInputs;
struct KrylovWorkspace;
struct MomentumScratch;

class FlowSolver {
 public:
  // Throws std::invalid_argument with words for bad input.
  FlowSolver(const Grid& grid, const Boundaries& boundaries, const FluidProperties& fluid,
             const SolverSettings& settings);
  ~FlowSolver();
  FlowSolver(const FlowSolver&) = delete;
  FlowSolver& operator=(const FlowSolver&) = delete;

  // Void fraction per cell (index order) at the END of the coming step; the
  // first call sets the old level too, so d(eps)/dt starts at 0. Each value
  // in (0, 1]. Until called, eps = 1.
  void set_void_fraction(const std::vector<double>& eps);
  // Particle momentum exchange for the coming step (and later ones until
  // replaced), per cell: force per unit CELL volume on the gas
  // S(u) = source - beta (u - u_star) (docs/coupling.md), beta >= 0 implicit.
  void set_particle_momentum(const std::vector<Vec3>& source, const std::vector<double>& beta,
                             const std::vector<Vec3>& u_star);
  void set_time_step(double dt);
  double time_step() const { return settings_.time_step; }

  // The state a step carries to the next (a checkpoint), and back: a
  // solver of the same grid, boundaries and settings restored from it steps
  // on bit for bit. restore() throws std::invalid_argument naming the field
  // whose size does not fit this grid.
  FlowState save() const;
  void restore(const FlowState& s);

  // Advances by one time step. Throws std::runtime_error with words when a
  // linear solver does not converge or a value becomes non-finite.
  StepStats step();
  double time() const { return time_; }

  // Cell-centred fields (index order): interstitial gas velocity u, du_i/dx_j
  // (row major, m[3i + j]), the pressure gradient (Pa/m; the pressure holds
  // the hydrostatic part, so still gas has grad p = rho g, except along a
  // periodic axis, where p is periodic and g drives the flow), the pressure.
  std::vector<Vec3> cell_velocity() const;
  std::vector<Mat3> velocity_gradient() const;
  std::vector<Vec3> pressure_gradient() const;
  // The three above at once, into the caller's vectors: what a coupled step
  // sends each CFD step. The cell velocity is computed once, and neither
  // these vectors nor the solver's work arrays for them are allocated
  // again after the first call (on a large mesh, fresh pages each step cost
  // more than the fields themselves).
  void coupling_fields(std::vector<Vec3>& u, std::vector<Mat3>& grad_u, std::vector<Vec3>& grad_p) const;
  std::vector<double> pressure() const;
  std::vector<double> void_fraction() const;
  const Grid& grid() const { return grid_; }

  // Velocity component d (interstitial) on the d-faces: the box of faces is
  // the cell box with n_d + 1 faces along d (n_d on a periodic axis), index
  // i + m0 (j + m1 k).
  std::vector<double> face_velocity(int d) const;
  // Net outward gas volume flux (sum of eps_f u . n A, m^3/s) through each
  // boundary face xmin..zmax in the last step; 0 on periodic faces.
  std::array<double, 6> boundary_outflow() const;
  // d/dt of the gas volume sum V eps over the last step, m^3/s.
  double gas_volume_rate() const;

 private:
  // The time derivative's coefficients, (a0 f^{n+1} + a1 f^n + a2 f^{n-1}) / dt,
  // and the extrapolation u* = u^n + w (u^n - u^{n-1}) of the explicit terms.
  struct TimeLevels {
    double a0 = 1.0, a1 = -1.0, a2 = 0.0, w = 0.0;
    bool bdf2 = false;  // BDF2 with a previous level to use
  };
  TimeLevels time_levels() const;
  CellFieldInputs coupling_inputs() const;
  void explicit_fields(const TimeLevels& tl, const double* flux_ex[3]);
  void predict_momentum(StepStats& stats, const TimeLevels& tl);
  void project(StepStats& stats, const TimeLevels& tl);
  void gas_volume_rate_of_step(const TimeLevels& tl);
  void set_inlet_factors(double t);

  Grid grid_;
  Boundaries boundaries_;
  FluidProperties fluid_;
  SolverSettings settings_;
  std::unique_ptr<Mesh> mesh_;
  double time_ = 0.0;
  bool void_fraction_set_ = false;
  bool has_outlet_ = false;
  double last_volume_rate_ = 0.0;
  bool has_history_ = false;  // a step was taken: level n - 1 exists
  double dt_old_ = 0.0;       // the last step's dt

  DeviceArray<double> eps_, eps_old_, p_, dp_, beta_;
  DeviceArray<Vec3> source_, u_star_;
  DeviceArray<double> u_[3], flux_[3], eps_f_[3], beta_f_[3], src_f_[3], corr_[3];
  // Explicit velocity and fluxes of the step (u^n or extrapolated), and for
  // BDF2 the level n - 1 and a copy of u^n.
  DeviceArray<double> u_ex_[3], flux_ex_[3], u_old2_[3], flux_old2_[3], u_n_[3], eps_old2_;
  std::unique_ptr<Stencil> momentum_, pressure_;
  std::unique_ptr<MomentumScratch> momentum_scratch_;
  std::unique_ptr<Preconditioner> preconditioner_;
  std::unique_ptr<KrylovWorkspace> workspace_;
  std::unique_ptr<ChunkSums> sums_;
  // coupling_fields()'s device arrays, kept between calls.
  mutable DeviceArray<Vec3> field_u_, field_grad_p_;
  mutable DeviceArray<Mat3> field_grad_u_;
};

}  // namespace winnow::cfd
