#pragma once
// The DEM side of one CFD-DEM coupling (He et al. 2020, section 2.2 and
// Eq. 13): takes the CFD mesh once, the fluid fields every CFD step, and
// advances the particles through that step in n = ceil(dt_F / dt_P) DEM
// sub-steps of dt_F / n, re-evaluating each particle's void fraction and
// fluid force at every sub-step against the frozen fluid field.
#include <vector>

#include "coupling/cell_coupling.hpp"
#include "coupling/cell_locator.hpp"
#include "coupling/drag_law.hpp"
#include "coupling/fluid_field.hpp"
#include "coupling/fluid_force.hpp"
#include "coupling/particle_void_fraction.hpp"
#include "dem/dem_system.hpp"

namespace winnow {

// Which void fraction the drag law is given (docs/coupling.md, "Which void
// fraction the drag law sees").
enum class DragVoidFraction {
  // The host cell's ε_c, as last returned to the CFD code (the field its
  // momentum equation uses in this step), frozen over the step's sub-steps.
  cell,
  // The particle's own sampling-sphere value (He et al. 2020, Eq. 10),
  // re-evaluated at every sub-step.
  particle,
};
// Names for case files and messages: "cell", "particle".
const char* drag_void_fraction_name(DragVoidFraction v);
bool parse_drag_void_fraction(const char* name, DragVoidFraction& v);

struct CouplingSettings {
  DragLaw drag;
  DragVoidFraction drag_void_fraction = DragVoidFraction::cell;
  VoidFractionSettings void_fraction;
  // How particles are mapped onto cells for the cell void fraction and
  // source (docs/coupling.md): conservative shares by default.
  CellCouplingMode cell_mode = CellCouplingMode::particle_shares;
  CellCouplingSettings cells;
  // Return the mean of the cell fields over the sub-steps of a CFD step
  // instead of their value after the last sub-step.
  bool average_over_substeps = false;
};

// Wall-clock seconds spent in the coupling kernels, when timing is on
// (each timed section ends with a device synchronisation, so on a GPU the
// times are the kernels', at the price of that synchronisation).
struct CouplingTimings {
  double particle_void_fraction = 0.0;  // Eq. 10 (drag_void_fraction = particle)
  double fluid_force = 0.0;             // host cell, Eq. 9, drag law, Eqs. 5-6
  double cells = 0.0;                   // cell void fraction and sources
  long force_evaluations = 0, cell_passes = 0;
  double total() const { return particle_void_fraction + fluid_force + cells; }
};

class FluidCoupling {
 public:
  // Couples `dem` (kept by reference; it must outlive this object, which
  // installs itself as the DEM's force hook).
  FluidCoupling(DemSystem& dem, const CouplingSettings& settings);
  ~FluidCoupling();
  FluidCoupling(const FluidCoupling&) = delete;
  FluidCoupling& operator=(const FluidCoupling&) = delete;

  // The CFD cells and time step, once and again whenever the mesh changes.
  // Sets the DEM sub-step (set_time_step) and fills cell_results() for the
  // particles as they are: the void fraction the CFD code needs before its
  // first step (sources zero: no fluid field yet). Throws
  // std::invalid_argument for a bad mesh or time step.
  void set_mesh(const FluidMesh& mesh, double fluid_time_step);
  // A new CFD time step for the same mesh: the DEM sub-step becomes
  // dt_F / ceil(dt_F / dt_P), dt_P the DEM's own (Rayleigh-limited) step.
  void set_time_step(double fluid_time_step);
  // The fluid fields of the coming CFD step (throws for wrong sizes or
  // non-finite values).
  void set_fluid(const FluidState& state);
  // Advances the particles by one CFD step and then fills cell_results():
  // per cell void fraction, momentum source (force per volume on the
  // fluid), implicit drag coefficient and drag-weighted particle velocity.
  void advance();
  // Recomputes cell_results() for the particles and fluid forces as they
  // are, without advancing (e.g. a fixed bed).
  void evaluate_cells();
  const CellCouplingResult& cell_results() const { return cells_out_; }

  // The per-particle fluid forces, for a checkpoint (views of the device
  // arrays, the fluid part of DemSystem::state_view), and back after the
  // DEM system has restored the particles, before set_mesh: then set_mesh
  // keeps them (its cell results carry the sources) and the first
  // set_fluid does not recompute the particles' forces (they are the run's).
  // restore throws std::invalid_argument for arrays that do not match the
  // particles.
  void add_to(DemStateView& view) const;
  void restore(const FluidForceState& state);

  void enable_timing(bool on) { timing_ = on; }
  const CouplingTimings& timings() const { return timings_; }

  int substeps() const { return substeps_; }
  double fluid_time_step() const { return fluid_dt_; }
  // Per-particle state of the last evaluation, copied to the host in id order.
  struct ParticleReport {
    std::vector<std::int64_t> id;
    std::vector<double> void_fraction, drag_coefficient;
    std::vector<int> host_cell;
    std::vector<Vec3> drag_force, fluid_velocity;
  };
  ParticleReport particle_report() const;

  // Building block of the force hook (public: CUDA lambdas).
  void evaluate_particle_forces();

 private:
  void update_void_fractions();
  void zero_forces();
  void forget_host_margins();
  void accumulate_cells();

  DemSystem& dem_;
  CouplingSettings settings_;
  double particle_dt_ = 0.0;  // the DEM's own step, before sub-stepping
  double fluid_dt_ = 0.0;
  int substeps_ = 0;
  bool record_forces_ = true;  // false on the sub-steps no cell pass follows
  FluidMesh mesh_;
  bool have_fluid_ = false;
  bool restored_ = false;  // forces_ came from a checkpoint (restore)
  FluidState state_;
  DeviceArray<Vec3> velocity_, pressure_gradient_;
  DeviceArray<Mat3> velocity_gradient_;
  ParticleVoidFraction void_fraction_method_;
  DeviceArray<double> void_fraction_;
  ParticleFluidForces forces_;
  CellCoupling cells_;
  CellCouplingResult cells_out_;
  bool timing_ = false;
  CouplingTimings timings_;
};

}  // namespace winnow
