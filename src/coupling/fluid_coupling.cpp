#include "coupling/fluid_coupling.hpp"

#include "core/device_memory.hpp"
#include "core/stage_timer.hpp"

#include <fmt/format.h>
#include <cmath>
#include <string>
#include <stdexcept>

namespace winnow {

const char* drag_void_fraction_name(DragVoidFraction v) {
  return v == DragVoidFraction::cell ? "cell" : "particle";
}

bool parse_drag_void_fraction(const char* name, DragVoidFraction& v) {
  const std::string s = name;
  if (s == "cell") v = DragVoidFraction::cell;
  else if (s == "particle") v = DragVoidFraction::particle;
  else return false;
  return true;
}

FluidCoupling::FluidCoupling(DemSystem& dem, const CouplingSettings& settings)
    : dem_(dem), settings_(settings), particle_dt_(dem.time_step()), void_fraction_method_(settings.void_fraction),
      cells_(settings.cells) {
  dem_.set_force_hook([this] { evaluate_particle_forces(); });
  // The host cells seed the next search: they follow their particles
  // through re-sorts, removals and insertions (new ones start unseeded).
  dem_.particles().attach(&forces_.host_cell);
  dem_.particles().attach(&forces_.host_anchor);
  dem_.particles().attach(&forces_.host_margin2);
}

FluidCoupling::~FluidCoupling() {
  dem_.set_force_hook({});
  dem_.particles().detach(&forces_.host_cell);
  dem_.particles().detach(&forces_.host_anchor);
  dem_.particles().detach(&forces_.host_margin2);
}

void FluidCoupling::set_mesh(const FluidMesh& mesh, double fluid_time_step) {
  check_fluid_mesh(mesh);
  set_time_step(fluid_time_step);
  mesh_ = mesh;
  cells_.set_mesh(mesh);  // builds the host-cell locator that both use
  have_fluid_ = false;
  forget_host_margins();
  if (restored_) {
    // The hosts only seed the cell search, but must be cells of this mesh.
    std::vector<int> host = forces_.host_cell.to_host();
    for (int& c : host)
      if (c < 0 || std::size_t(c) >= mesh.size()) c = 0;
    forces_.host_cell.assign(host);
  } else {
    zero_forces();
  }
  evaluate_cells();
}

// Before the first fluid field (or after a new mesh) the forces hold no
// fluid yet and a restart must compute them from its first field, as the run
// would have: then nothing is saved.
void FluidCoupling::add_to(DemStateView& v) const {
  v.fluid_present = have_fluid_;
  if (!have_fluid_) return;
  v.host_cell = StateArray::of(forces_.host_cell);
  v.drag_force = StateArray::of(forces_.drag_force);
  v.fluid_velocity = StateArray::of(forces_.fluid_velocity);
  v.drag_coefficient = StateArray::of(forces_.drag_coefficient);
  v.void_fraction = StateArray::of(forces_.void_fraction);
}

void FluidCoupling::restore(const FluidForceState& f) {
  if (!f.present) return;
  const std::size_t n = dem_.particles().size();
  for (std::size_t len : {f.host_cell.size(), f.drag_force.size(), f.fluid_velocity.size(), f.drag_coefficient.size(),
                          f.void_fraction.size()})
    if (len != n)
      throw std::invalid_argument(
          fmt::format("the checkpoint's fluid forces are for {} particles, but it holds {}", len, n));
  forces_.host_cell.assign(f.host_cell);
  forces_.drag_force.assign(f.drag_force);
  forces_.fluid_velocity.assign(f.fluid_velocity);
  forces_.drag_coefficient.assign(f.drag_coefficient);
  forces_.void_fraction.assign(f.void_fraction);
  forget_host_margins();  // not in a checkpoint: the first evaluation searches
  restored_ = true;
}

// The hosts' margins hold only for the hosts they were found with: empty,
// the next evaluation searches every particle's host and lists them anew.
void FluidCoupling::forget_host_margins() {
  forces_.host_anchor.resize(0);
  forces_.host_margin2.resize(0);
}

void FluidCoupling::set_time_step(double fluid_time_step) {
  if (!(fluid_time_step > 0.0) || !std::isfinite(fluid_time_step))
    throw std::invalid_argument(fmt::format("the CFD time step {} must be a positive number", fluid_time_step));
  const double n = std::ceil(fluid_time_step / particle_dt_ * (1.0 - 1e-12));  // Eq. 13
  if (n > 1e9)
    throw std::invalid_argument(fmt::format("the CFD step {:.4g} s would take {:.3g} DEM sub-steps of {:.4g} s",
                                            fluid_time_step, n, particle_dt_));
  substeps_ = int(n);
  fluid_dt_ = fluid_time_step;
  dem_.set_time_step(fluid_time_step / substeps_);
}

// No fluid field yet: every particle's fluid force is zero, so the first
// cell results carry the void fraction only.
void FluidCoupling::zero_forces() {
  const std::size_t n = dem_.particles().size();
  for (auto* a : {&forces_.drag_force, &forces_.fluid_velocity}) {
    a->resize(n);
    a->fill_zero();
  }
  for (auto* a : {&forces_.drag_coefficient, &forces_.void_fraction}) {
    a->resize(n);
    a->fill_zero();
  }
  forces_.host_cell.resize(n);
  forces_.host_cell.fill_zero();
  forget_host_margins();
}

void FluidCoupling::evaluate_cells() {
  if (substeps_ == 0) throw std::logic_error("FluidCoupling::evaluate_cells before set_mesh");
  cells_.reset();
  accumulate_cells();
  cells_.average(cells_out_);
}

void FluidCoupling::accumulate_cells() {
  timed(timing_, timings_.cells,
        [&] { cells_.accumulate(settings_.cell_mode, dem_.particles(), forces_, dem_.settings().periodic); });
  ++timings_.cell_passes;
}

void FluidCoupling::set_fluid(const FluidState& state) {
  if (substeps_ == 0) throw std::logic_error("FluidCoupling::set_fluid before set_mesh");
  check_fluid_state(state, mesh_.size());
  state_.density = state.density;
  state_.viscosity = state.viscosity;
  velocity_.assign(state.velocity);
  velocity_gradient_.assign(state.velocity_gradient);
  pressure_gradient_.assign(state.pressure_gradient);
  const bool first = !have_fluid_;
  have_fluid_ = true;
  // The first half kick must see the fluid too; after a restore it uses the
  // forces the run had, which did.
  if (first && !restored_) dem_.recompute_forces();
  restored_ = false;
}

void FluidCoupling::advance() {
  if (!have_fluid_) throw std::logic_error("FluidCoupling::advance before set_fluid");
  cells_.reset();
  struct RecordAgain {  // however the loop ends, other evaluations record
    bool& record;
    ~RecordAgain() { record = true; }
  } again{record_forces_};
  for (int k = 0; k < substeps_; ++k) {
    const bool cell_pass = settings_.average_over_substeps || k == substeps_ - 1;
    record_forces_ = cell_pass;  // the record is read by the cell pass only
    dem_.step();                 // the force hook evaluates forces_ at this sub-step's positions
    if (cell_pass) accumulate_cells();
  }
  cells_.average(cells_out_);
}

void FluidCoupling::evaluate_particle_forces() {
  if (!have_fluid_) return;
  if (dem_.particles().size() == 0) {  // nothing to push; the cell pass then sees no particles
    zero_forces();
    return;
  }
  FluidForceInputs in;
  if (settings_.drag_void_fraction == DragVoidFraction::particle) {
    timed(timing_, timings_.particle_void_fraction, [&] { update_void_fractions(); });
    in.void_fraction = void_fraction_.data();
  } else {
    in.cell_void_fraction = cells_out_.void_fraction.data();
  }
  in.cells = cells_.locator().view();
  in.fluid = FluidFieldView{cells_.locator().centres().data(), velocity_.data(), velocity_gradient_.data(), pressure_gradient_.data(),
                            state_.density, state_.viscosity};
  in.drag = settings_.drag;
  in.record = record_forces_;
  // The last hosts seed the search (-1 for a particle inserted since).
  const std::size_t n = dem_.particles().size();
  if (forces_.host_cell.size() == n) {
    in.previous_host = forces_.host_cell.data();
    if (forces_.host_anchor.size() == n && forces_.host_margin2.size() == n) {
      in.host_anchor = forces_.host_anchor.data();
      in.host_margin2 = forces_.host_margin2.data();
    }
  }
  timed(timing_, timings_.fluid_force, [&] { compute_fluid_forces(dem_.particles(), in, forces_); });
  ++timings_.force_evaluations;
}

void FluidCoupling::update_void_fractions() {
  void_fraction_method_.compute(dem_.particles(), dem_.walls(), dem_.settings().periodic, void_fraction_);
}

FluidCoupling::ParticleReport FluidCoupling::particle_report() const {
  const HostParticles p = dem_.particles().download();
  const std::vector<std::size_t> index = p.index_by_id();
  const std::vector<double> eps = forces_.void_fraction.to_host(), k = forces_.drag_coefficient.to_host();
  const std::vector<int> cell = forces_.host_cell.to_host();
  const std::vector<Vec3> drag = forces_.drag_force.to_host(), u = forces_.fluid_velocity.to_host();
  ParticleReport r;
  for (std::size_t i : index) {
    if (i == std::size_t(-1) || i >= eps.size() || i >= cell.size()) continue;
    r.id.push_back(p.id[i]);
    r.void_fraction.push_back(eps[i]);
    r.drag_coefficient.push_back(k[i]);
    r.host_cell.push_back(cell[i]);
    r.drag_force.push_back(drag[i]);
    r.fluid_velocity.push_back(u[i]);
  }
  return r;
}

}  // namespace winnow
