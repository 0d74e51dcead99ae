// The time step of the built-in solver (docs/cfd.md "One time step"):
//  1. face fields: eps_f, beta_f, sources and correction coefficients;
//  2. the explicit velocity and fluxes (level n, or BDF2's extrapolation);
//  3. momentum predictor u^ per component, implicit in viscosity, upwind
//     convection and beta, with the old pressure (incremental projection);
//  4. pressure correction p' from continuity with d(eps)/dt, by the same
//     time formula (Euler or BDF2) as du/dt;
//  5. u = u^ - dt' eps_f / (rho eps_f + beta_f dt') grad p', dt' = dt / a0, p += p'.
// Host code: it owns the arrays and calls the kernels of the other files.
#include "cfd/flow_solver.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cfd/cell_fields.hpp"
#include "cfd/face_fields.hpp"
#include "cfd/krylov.hpp"
#include "cfd/mesh.hpp"
#include "cfd/momentum.hpp"
#include "cfd/multigrid.hpp"
#include "cfd/pressure.hpp"

namespace winnow::cfd {

namespace {

std::vector<double> hydrostatic_pressure(const Grid& grid, const Boundaries& bc, const FluidProperties& fluid,
                                         bool& has_outlet) {
  // Reference: the first pressure outlet's centre, else the domain centre at 0 Pa.
  Vec3 ref{0.5 * (grid.x.front() + grid.x.back()), 0.5 * (grid.y.front() + grid.y.back()),
           0.5 * (grid.z.front() + grid.z.back())};
  double p_ref = 0.0;
  has_outlet = false;
  for (int b = 0; b < 6 && !has_outlet; ++b) {
    if (bc[b].kind != BoundaryKind::pressure_outlet) continue;
    has_outlet = true;
    p_ref = bc[b].pressure;
    const std::vector<double>& f = grid.axis(b / 2);
    const double at = b % 2 ? f.back() : f.front();
    (b / 2 == 0 ? ref.x : (b / 2 == 1 ? ref.y : ref.z)) = at;
  }
  // Only along non-periodic axes: p is periodic along a periodic one.
  Vec3 g = fluid.gravity;
  if (bc[0].kind == BoundaryKind::periodic) g.x = 0.0;
  if (bc[2].kind == BoundaryKind::periodic) g.y = 0.0;
  if (bc[4].kind == BoundaryKind::periodic) g.z = 0.0;
  std::vector<double> p(grid.cells());
  for (int k = 0; k < grid.nz(); ++k)
    for (int j = 0; j < grid.ny(); ++j)
      for (int i = 0; i < grid.nx(); ++i)
        p[grid.index(i, j, k)] = p_ref + fluid.density * dot(g, grid.centre(i, j, k) - ref);
  return p;
}

void require_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want) {
    std::ostringstream s;
    s << "cfd solver: " << what << " has " << got << " values; the grid has " << want << " cells";
    throw std::invalid_argument(s.str());
  }
}


CellFieldInputs make_cell_inputs(const Mesh& mesh, const DeviceArray<double>* u, const DeviceArray<double>* flux,
                                 const DeviceArray<double>& p, const DeviceArray<double>& eps,
                                 const FluidProperties& fluid, double dt) {
  CellFieldInputs ci;
  ci.g = mesh.view();
  ci.bc = mesh.boundary_view();
  for (int d = 0; d < 3; ++d) {
    ci.u[d] = u[d].data();
    ci.flux[d] = flux[d].data();
    ci.gravity[d] = comp(fluid.gravity, d);
  }
  ci.p = p.data();
  ci.eps = eps.data();
  ci.eps_old = eps.data();
  ci.volume = mesh.volumes();
  ci.density = fluid.density;
  ci.dt = dt;
  return ci;
}

}  // namespace

FlowSolver::FlowSolver(const Grid& grid, const Boundaries& boundaries, const FluidProperties& fluid,
                       const SolverSettings& settings)
    : grid_(grid), boundaries_(boundaries), fluid_(fluid), settings_(settings) {
  validate(grid_);
  validate(boundaries_);
  validate(fluid_);
  validate(settings_);
  mesh_ = std::make_unique<Mesh>(grid_, boundaries_, fluid_);
  set_inlet_factors(0.0);
  const std::size_t n = grid_.cells();
  eps_.assign(std::vector<double>(n, 1.0));
  eps_old_ = eps_;
  eps_old2_ = eps_;
  p_.assign(hydrostatic_pressure(grid_, boundaries_, fluid_, has_outlet_));
  dp_.assign(std::vector<double>(n, 0.0));
  beta_.assign(std::vector<double>(n, 0.0));
  source_.assign(std::vector<Vec3>(n, Vec3{}));
  u_star_.assign(std::vector<Vec3>(n, Vec3{}));
  for (int d = 0; d < 3; ++d) {
    const std::size_t nf = mesh_->view().faces[d].size();
    for (DeviceArray<double>* a : {&u_[d], &flux_[d], &eps_f_[d], &beta_f_[d], &src_f_[d], &corr_[d], &u_ex_[d],
                                   &flux_ex_[d], &u_old2_[d], &flux_old2_[d], &u_n_[d]})
      a->assign(std::vector<double>(nf, 0.0));
  }
  momentum_ = std::make_unique<Stencil>();
  momentum_scratch_ = std::make_unique<MomentumScratch>();
  pressure_ = std::make_unique<Stencil>();
  pressure_->resize(mesh_->view().cells, true);
  if (settings_.multigrid) preconditioner_ = std::make_unique<MultigridPreconditioner>(mesh_->view());
  else preconditioner_ = std::make_unique<JacobiPreconditioner>();
  workspace_ = std::make_unique<KrylovWorkspace>();
  sums_ = std::make_unique<ChunkSums>();
}

FlowSolver::~FlowSolver() = default;

void FlowSolver::set_void_fraction(const std::vector<double>& eps) {
  require_size(eps.size(), grid_.cells(), "the void fraction");
  for (std::size_t c = 0; c < eps.size(); ++c)
    if (!(eps[c] > 0.0 && eps[c] <= 1.0)) {
      std::ostringstream s;
      s << "cfd solver: the void fraction of cell " << c << " is " << eps[c] << "; it must lie in (0, 1]";
      throw std::invalid_argument(s.str());
    }
  eps_.assign(eps);
  if (!void_fraction_set_) eps_old_ = eps_old2_ = eps_;
  void_fraction_set_ = true;
}

void FlowSolver::set_particle_momentum(const std::vector<Vec3>& source, const std::vector<double>& beta,
                                       const std::vector<Vec3>& u_star) {
  const std::size_t n = grid_.cells();
  require_size(source.size(), n, "the momentum source");
  require_size(beta.size(), n, "the drag coefficient beta");
  require_size(u_star.size(), n, "u_star");
  for (std::size_t c = 0; c < n; ++c) {
    const bool ok = std::isfinite(source[c].x) && std::isfinite(source[c].y) && std::isfinite(source[c].z) &&
                    std::isfinite(u_star[c].x) && std::isfinite(u_star[c].y) && std::isfinite(u_star[c].z) &&
                    std::isfinite(beta[c]) && beta[c] >= 0.0;
    if (!ok) {
      std::ostringstream s;
      s << "cfd solver: cell " << c << " has a non-finite source or u_star, or beta " << beta[c]
        << " (beta must be finite and >= 0)";
      throw std::invalid_argument(s.str());
    }
  }
  source_.assign(source);
  beta_.assign(beta);
  u_star_.assign(u_star);
}

void FlowSolver::set_time_step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("cfd solver: time step must be positive and finite, got " + std::to_string(dt));
  settings_.time_step = dt;
}

FlowState FlowSolver::save() const {
  FlowState s;
  s.time = time_;
  s.time_step = settings_.time_step;
  s.last_step = dt_old_;
  s.has_history = has_history_;
  s.void_fraction_set = void_fraction_set_;
  s.gas_volume_rate = last_volume_rate_;
  s.eps = eps_.to_host();
  s.eps_old = eps_old_.to_host();
  s.eps_old2 = eps_old2_.to_host();
  s.pressure = p_.to_host();
  s.beta = beta_.to_host();
  s.source = source_.to_host();
  s.u_star = u_star_.to_host();
  for (int d = 0; d < 3; ++d) {
    s.u[d] = u_[d].to_host();
    s.flux[d] = flux_[d].to_host();
    s.u_old2[d] = u_old2_[d].to_host();
    s.flux_old2[d] = flux_old2_[d].to_host();
  }
  return s;
}

void FlowSolver::restore(const FlowState& s) {
  const std::size_t n = grid_.cells();
  for (const auto& [field, size] : {std::pair{"eps", s.eps.size()}, {"eps_old", s.eps_old.size()},
                                    {"eps_old2", s.eps_old2.size()}, {"pressure", s.pressure.size()},
                                    {"beta", s.beta.size()}, {"source", s.source.size()}, {"u_star", s.u_star.size()}})
    require_size(size, n, field);
  for (int d = 0; d < 3; ++d) {
    const std::size_t nf = u_[d].size();
    for (const auto& [field, size] : {std::pair{"u", s.u[d].size()}, {"flux", s.flux[d].size()},
                                      {"u_old2", s.u_old2[d].size()}, {"flux_old2", s.flux_old2[d].size()}})
      if (size != nf) {
        std::ostringstream m;
        m << "cfd solver: the saved " << field << " of component " << d << " has " << size << " faces; the grid has "
          << nf;
        throw std::invalid_argument(m.str());
      }
  }
  set_time_step(s.time_step);
  time_ = s.time;
  set_inlet_factors(time_);  // as the step that ended at time_ left them
  dt_old_ = s.last_step;
  has_history_ = s.has_history;
  void_fraction_set_ = s.void_fraction_set;
  last_volume_rate_ = s.gas_volume_rate;
  eps_.assign(s.eps);
  eps_old_.assign(s.eps_old);
  eps_old2_.assign(s.eps_old2);
  p_.assign(s.pressure);
  beta_.assign(s.beta);
  source_.assign(s.source);
  u_star_.assign(s.u_star);
  for (int d = 0; d < 3; ++d) {
    u_[d].assign(s.u[d]);
    flux_[d].assign(s.flux[d]);
    u_old2_[d].assign(s.u_old2[d]);
    flux_old2_[d].assign(s.flux_old2[d]);
  }
}

FlowSolver::TimeLevels FlowSolver::time_levels() const {
  TimeLevels tl;
  if (settings_.time_scheme != TimeScheme::bdf2 || !has_history_) return tl;  // Euler (also BDF2's first step)
  // Variable-step BDF2 (e.g. Hairer & Wanner, Solving ODEs II, Sec. III.5):
  // w = dt_n / dt_{n-1}; w = 1 gives (3/2, -2, 1/2).
  const double w = settings_.time_step / dt_old_;
  tl.a0 = (1.0 + 2.0 * w) / (1.0 + w);
  tl.a1 = -(1.0 + w);
  tl.a2 = w * w / (1.0 + w);
  tl.w = w;
  tl.bdf2 = true;
  return tl;
}

// The explicit terms' velocity u_ex_ and fluxes (flux_ex), all components,
// before any is solved: level n, or with BDF2 extrapolated to n + 1 (second
// order); for BDF2 level n is kept for the next step.
void FlowSolver::explicit_fields(const TimeLevels& tl, const double* flux_ex[3]) {
  const GridView& g = mesh_->view();
  for (int e = 0; e < 3; ++e) {
    explicit_velocity(g, mesh_->boundary_view(), e, tl.w, u_[e].data(), tl.bdf2 ? u_old2_[e].data() : nullptr,
                      u_ex_[e].data());
    flux_ex[e] = flux_[e].data();
    if (tl.bdf2) {
      extrapolate(flux_[e].size(), tl.w, flux_[e].data(), flux_old2_[e].data(), flux_ex_[e].data());
      flux_ex[e] = flux_ex_[e].data();
    }
    if (settings_.time_scheme == TimeScheme::bdf2) {
      u_n_[e] = u_[e];
      flux_old2_[e] = flux_[e];  // F^{n-1} of the next step (this step's is used up)
    }
  }
}

void FlowSolver::predict_momentum(StepStats& stats, const TimeLevels& tl) {
  const GridView& g = mesh_->view();
  const BoundaryView& bc = mesh_->boundary_view();
  const double dt = settings_.time_step;
  for (int d = 0; d < 3; ++d) {
    // The projection's coefficient inverts the time and drag parts of the
    // momentum diagonal, rho eps_f a0 / dt + beta_f: dt / a0 stands for dt.
    FaceFieldInputs fi{g, bc, eps_.data(), beta_.data(), source_.data(), u_star_.data(), fluid_.density, dt / tl.a0};
    compute_face_fields(fi, d, {eps_f_[d].data(), beta_f_[d].data(), src_f_[d].data(), corr_[d].data(), u_[d].data()});
  }
  const double* flux_ex[3];
  explicit_fields(tl, flux_ex);
  for (int d = 0; d < 3; ++d) {
    MomentumInputs mi;
    mi.g = g;
    mi.bc = bc;
    mi.d = d;
    mi.u = u_[d].data();
    mi.u_old2 = tl.bdf2 ? u_old2_[d].data() : nullptr;
    for (int e = 0; e < 3; ++e) {
      mi.u_ex[e] = u_ex_[e].data();
      mi.flux[e] = flux_ex[e];
    }
    mi.a0 = tl.a0;
    mi.a1 = tl.a1;
    mi.a2 = tl.a2;
    mi.deviatoric = settings_.viscous_stress == ViscousStress::deviatoric ? 1 : 0;
    mi.eps = eps_.data();
    mi.p = p_.data();
    mi.eps_f = eps_f_[d].data();
    mi.beta_f = beta_f_[d].data();
    mi.src_f = src_f_[d].data();
    mi.density = fluid_.density;
    mi.viscosity = fluid_.viscosity;
    mi.dt = dt;
    mi.gravity = comp(fluid_.gravity, d);
    momentum_->resize(g.faces[d]);
    assemble_momentum(mi, *momentum_scratch_, *momentum_);
    const SolveResult r = solve_bicgstab(*momentum_, u_[d].data(), settings_.momentum_tolerance,
                                         settings_.max_momentum_iterations, *workspace_);
    stats.momentum_iterations += r.iterations;
    if (!r.converged) {
      std::ostringstream s;
      s << "cfd solver: the momentum equation of u_" << "xyz"[d] << " did not converge at t = " << time_ << " ("
        << r.iterations << " iterations, relative residual " << r.residual << ", tolerance "
        << settings_.momentum_tolerance << ")";
      throw std::runtime_error(s.str());
    }
  }
}

void FlowSolver::project(StepStats& stats, const TimeLevels& tl) {
  PressureInputs pi;
  pi.g = mesh_->view();
  pi.bc = mesh_->boundary_view();
  pi.volume = mesh_->volumes();
  pi.eps = eps_.data();
  pi.eps_old = eps_old_.data();
  pi.eps_old2 = tl.bdf2 ? eps_old2_.data() : nullptr;
  pi.a0 = tl.a0;
  pi.a1 = tl.a1;
  pi.a2 = tl.a2;
  for (int d = 0; d < 3; ++d) {
    pi.u[d] = u_[d].data();
    pi.eps_f[d] = eps_f_[d].data();
    pi.corr[d] = corr_[d].data();
  }
  pi.dt = settings_.time_step;
  assemble_pressure(pi, *pressure_);
  if (auto* mg = dynamic_cast<MultigridPreconditioner*>(preconditioner_.get())) mg->setup(*pressure_);
  else static_cast<JacobiPreconditioner*>(preconditioner_.get())->setup(*pressure_);
  dp_.fill_zero();
  const SolveResult r = solve_cg(*pressure_, dp_.data(), *preconditioner_, settings_.pressure_tolerance,
                                 settings_.max_pressure_iterations, *workspace_, !has_outlet_);
  stats.pressure_iterations = r.iterations;
  stats.pressure_residual = r.residual;
  if (!r.converged) {
    std::ostringstream s;
    s << "cfd solver: the pressure equation did not converge at t = " << time_ << " (" << r.iterations
      << " iterations, relative residual " << r.residual << ", tolerance " << settings_.pressure_tolerance << ")";
    throw std::runtime_error(s.str());
  }
  for (int d = 0; d < 3; ++d) correct_velocity(pi, d, dp_.data(), u_[d].data(), flux_[d].data());
  add_correction(grid_.cells(), dp_.data(), p_.data());
}

// Each scheduled inlet's factor at time t (cfd/inlet_schedule.hpp); a step
// takes its end time's, as the other implicit terms are at the new level.
void FlowSolver::set_inlet_factors(double t) {
  for (int b = 0; b < 6; ++b)
    if (!boundaries_[b].schedule.empty()) mesh_->set_inlet_factor(b, schedule_factor(boundaries_[b].schedule, t));
}

StepStats FlowSolver::step() {
  const auto start = std::chrono::steady_clock::now();
  StepStats stats;
  set_inlet_factors(time_ + settings_.time_step);
  const TimeLevels tl = time_levels();
  predict_momentum(stats, tl);
  project(stats, tl);

  CellFieldInputs ci;
  ci.g = mesh_->view();
  ci.bc = mesh_->boundary_view();
  for (int d = 0; d < 3; ++d) {
    ci.u[d] = u_[d].data();
    ci.flux[d] = flux_[d].data();
  }
  ci.p = p_.data();
  ci.eps = eps_.data();
  ci.eps_old = eps_old_.data();
  ci.eps_old2 = tl.bdf2 ? eps_old2_.data() : nullptr;
  ci.a0 = tl.a0;
  ci.a1 = tl.a1;
  ci.a2 = tl.a2;
  ci.volume = mesh_->volumes();
  ci.density = fluid_.density;
  ci.dt = settings_.time_step;
  const StepDiagnostics diag = diagnose(ci, *sums_);
  if (!diag.finite) {
    std::ostringstream s;
    s << "cfd solver: a velocity or pressure became non-finite in the step from t = " << time_
      << " (dt = " << settings_.time_step << "; the largest Courant number was " << diag.max_courant << ")";
    throw std::runtime_error(s.str());
  }
  stats.mass_imbalance = diag.mass_imbalance;
  stats.max_courant = diag.max_courant;
  gas_volume_rate_of_step(tl);
  if (settings_.time_scheme == TimeScheme::bdf2) {  // level n becomes n - 1
    eps_old2_ = eps_old_;
    for (int d = 0; d < 3; ++d) u_old2_[d].swap(u_n_[d]);
  }
  eps_old_ = eps_;
  has_history_ = true;
  dt_old_ = settings_.time_step;
  time_ += settings_.time_step;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

// d/dt sum V eps as continuity saw it (the scheme's d(eps)/dt), so that
// outflow - inflow + this vanishes to the pressure tolerance.
void FlowSolver::gas_volume_rate_of_step(const TimeLevels& tl) {
  const std::vector<double> e = eps_.to_host(), eo = eps_old_.to_host(), eo2 = eps_old2_.to_host();
  double rate = 0.0;
  for (int k = 0; k < grid_.nz(); ++k)
    for (int j = 0; j < grid_.ny(); ++j)
      for (int i = 0; i < grid_.nx(); ++i) {
        const std::size_t c = grid_.index(i, j, k);
        rate += grid_.volume(i, j, k) * eps_change(e.data(), eo.data(), tl.bdf2 ? eo2.data() : nullptr, tl.a0, tl.a1,
                                                   tl.a2, c);
      }
  last_volume_rate_ = rate / settings_.time_step;
}

double FlowSolver::gas_volume_rate() const { return last_volume_rate_; }

std::vector<Vec3> FlowSolver::cell_velocity() const {
  DeviceArray<Vec3> out(grid_.cells());
  winnow::cfd::cell_velocity(make_cell_inputs(*mesh_, u_, flux_, p_, eps_, fluid_, settings_.time_step), out.data());
  return out.to_host();
}

std::vector<Mat3> FlowSolver::velocity_gradient() const {
  const CellFieldInputs ci = make_cell_inputs(*mesh_, u_, flux_, p_, eps_, fluid_, settings_.time_step);
  DeviceArray<Vec3> cu(grid_.cells());
  DeviceArray<Mat3> out(grid_.cells());
  winnow::cfd::cell_velocity(ci, cu.data());
  winnow::cfd::velocity_gradient(ci, cu.data(), out.data());
  return out.to_host();
}

std::vector<Vec3> FlowSolver::pressure_gradient() const {
  DeviceArray<Vec3> out(grid_.cells());
  winnow::cfd::pressure_gradient(coupling_inputs(), out.data());
  return out.to_host();
}

// The cell-field inputs with the particles' momentum (pressure_gradient's
// particle part: cfd/cell_fields.hpp).
CellFieldInputs FlowSolver::coupling_inputs() const {
  CellFieldInputs ci = make_cell_inputs(*mesh_, u_, flux_, p_, eps_, fluid_, settings_.time_step);
  ci.source = source_.data();
  ci.beta = beta_.data();
  ci.u_star = u_star_.data();
  return ci;
}

void FlowSolver::coupling_fields(std::vector<Vec3>& u, std::vector<Mat3>& grad_u, std::vector<Vec3>& grad_p) const {
  const CellFieldInputs ci = coupling_inputs();
  const std::size_t n = grid_.cells();
  field_u_.resize(n);
  field_grad_u_.resize(n);
  field_grad_p_.resize(n);
  winnow::cfd::cell_velocity(ci, field_u_.data());
  winnow::cfd::velocity_gradient(ci, field_u_.data(), field_grad_u_.data());
  winnow::cfd::pressure_gradient(ci, field_grad_p_.data());
  field_u_.copy_to_host(u);
  field_grad_u_.copy_to_host(grad_u);
  field_grad_p_.copy_to_host(grad_p);
  // The device copies go: held between steps they would add 120 bytes a
  // cell to the solver's own peak, for what re-faulting them costs.
  field_u_.release();
  field_grad_u_.release();
  field_grad_p_.release();
}

std::vector<double> FlowSolver::pressure() const { return p_.to_host(); }
std::vector<double> FlowSolver::void_fraction() const { return eps_.to_host(); }
std::vector<double> FlowSolver::face_velocity(int d) const {
  if (d < 0 || d > 2) throw std::invalid_argument("cfd solver: face_velocity: component must be 0, 1 or 2");
  return u_[d].to_host();
}

std::array<double, 6> FlowSolver::boundary_outflow() const {
  std::array<double, 6> out{};
  const GridView& g = mesh_->view();
  for (int d = 0; d < 3; ++d) {
    if (g.ax[d].periodic) continue;
    const std::vector<double> f = flux_[d].to_host();
    const Box& fb = g.faces[d];
    for (int s = 0; s < 2; ++s) {
      double sum = 0.0;
      const int at = s ? g.ax[d].n : 0;
      for (int k = 0; k < fb.m[2]; ++k)
        for (int j = 0; j < fb.m[1]; ++j)
          for (int i = 0; i < fb.m[0]; ++i) {
            const int ijk[3] = {i, j, k};
            if (ijk[d] == at) sum += f[fb.index(i, j, k)];
          }
      out[2 * d + s] = s ? sum : -sum;
    }
  }
  return out;
}

}  // namespace winnow::cfd
