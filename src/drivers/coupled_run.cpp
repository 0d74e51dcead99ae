#include "drivers/coupled_run.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "cfd/flow_solver.hpp"
#include "core/device_memory.hpp"
#include "core/memory_usage.hpp"
#include "core/stage_timer.hpp"
#include "drivers/coupled_timing.hpp"
#include "drivers/fluid_monitors.hpp"
#include "drivers/server_process.hpp"
#include "formats/case_file.hpp"
#include "formats/cfd_case.hpp"
#include "formats/fluid_checkpoint.hpp"
#include "formats/frame_writer.hpp"
#include "formats/progress.hpp"
#include "formats/timing_report.hpp"
#include "formats/vtk_writer.hpp"
#include "link/transport.h"
#include "winnow/client.h"

namespace winnow {

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void request_stop(int) { g_stop = 1; }

// SIGINT/SIGTERM set a flag the step loop reads; restored on destruction.
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    struct sigaction sa {};
    sa.sa_handler = request_stop;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the winnow executable (/proc/self/exe); pass it explicitly");
  return p.string();
}

// Where the DEM server listens: the case's [link] listen when it is a
// loopback address (both sides run on this machine), refused otherwise.
std::string server_listen_address(const DemCase& c) {
  winnow_address a{};
  winnow_wire_error err{};
  if (winnow_parse_address(c.link.listen.c_str(), &a, &err) != WINNOW_OK)
    throw std::runtime_error(fmt::format("{}: [link] listen: {}", c.file, err.text));
  if (!winnow_address_is_loopback(&a))
    throw std::runtime_error(fmt::format(
        "{}: [link] listen: \"{}\" reaches beyond this machine, but `winnow run` joins its two sides on this "
        "machine: use a loopback address (tcp://127.0.0.1:PORT, tcp://[::1]:PORT, unix:PATH; port 0 picks a free "
        "one), or leave the key out. To couple a CFD code on another machine, run `winnow dem serve`",
        c.file, c.link.listen));
  return c.link.listen;
}

// Centres and volumes of the solver's cells, in its index order.
void mesh_arrays(const cfd::Grid& g, std::vector<double>& centres, std::vector<double>& volumes) {
  centres.clear();
  volumes.clear();
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const Vec3 c = g.centre(i, j, k);
        centres.insert(centres.end(), {c.x, c.y, c.z});
        volumes.push_back(g.volume(i, j, k));
      }
}

template <class T>
std::vector<double> flat(const std::vector<T>& v) {
  const double* p = reinterpret_cast<const double*>(v.data());
  return std::vector<double>(p, p + v.size() * sizeof(T) / sizeof(double));
}

// The solver's vectors and tensors as the doubles the link carries, in
// place (Vec3 and Mat3 are packed doubles): no copy of a field per step.
static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Mat3) == 9 * sizeof(double), "packed doubles");
double* doubles(std::vector<Vec3>& v) { return &v.front().x; }
const double* doubles(const std::vector<Mat3>& v) { return &v.front().m[0]; }

class FluidFrames {
 public:
  // A restart at `time` keeps the frames the first run listed before it.
  FluidFrames(const std::string& dir, double time)
      : dir_(dir), series_((std::filesystem::path(dir) / "fluid.pvd").string()) {
    if (time > 0.0) frames_ = series_.keep_existing_before(time);
  }
  void write(double time, const cfd::FlowSolver& s) {
    const std::string name = fmt::format("fluid_{:06d}.vtr", frames_++);
    const cfd::Grid& g = s.grid();
    write_rectilinear_vtr((std::filesystem::path(dir_) / name).string(), g.x, g.y, g.z,
                          {{"pressure", 1, s.pressure()},
                           {"void_fraction", 1, s.void_fraction()},
                           {"velocity", 3, flat(s.cell_velocity())}});
    series_.add(time, name);
  }
  int frames() const { return frames_; }

 private:
  std::string dir_;
  PvdSeries series_;
  int frames_ = 0;
};

// Where one CFD step of `winnow run` went (cfd_timing.csv).
struct ClientStepTimes {
  double prepare = 0.0;                               // the solver's fields into the arrays FIELDS carries
  double exchange[WINNOW_EXCHANGE_TIMINGS] = {};      // winnow_exchange_timings
  double apply = 0.0;                                 // the results into the solver
  double cfd = 0.0;                                   // the fluid solve
  double output = 0.0;                                // monitors and fluid frames
  double call = 0.0;                                  // the instant winnow_exchange was called
};

const std::vector<std::string> kClientTimingParts = {
    "exchange.prepare", "exchange.encode", "exchange.send", "exchange.wait", "exchange.receive",
    "exchange.decode",  "exchange.apply",  "cfd.solve",     "output"};

// What one coupled run holds: the two sides, the link, the output.
class CoupledRun {
 public:
  CoupledRun(const std::string& case_path, const CoupledRunOptions& o, std::FILE* log);
  ~CoupledRun() = default;
  CoupledRunSummary run();

 private:
  void read_restart(const std::string& dir);
  void connect(const std::string& address);
  void exchange(long step);
  void write_fluid_checkpoint_now(long step);
  void write_output(long step, bool force);
  std::string status() const;
  void record_step(long step);
  void write_timing_reports() const;

  DemCase dem_;
  CfdCase cfd_;
  CoupledRunOptions options_;
  std::FILE* log_;
  std::string dir_;
  std::unique_ptr<ServerProcess> server_;
  // Closed however the run ends, a constructor that throws after connecting
  // included (a refused MESH: the client's memory was leaked before).
  struct CloseLink {
    void operator()(winnow_client* c) const { winnow_close(c); }
  };
  std::unique_ptr<winnow_client, CloseLink> link_;
  std::unique_ptr<cfd::FlowSolver> solver_;
  std::size_t n_ = 0;
  std::vector<double> eps_, beta_;
  std::vector<Vec3> source_, vp_;
  std::vector<Vec3> u_, grad_p_;  // the fields FIELDS carries, kept between steps (FlowSolver::coupling_fields)
  std::vector<Mat3> grad_u_;
  std::unique_ptr<FluidFrames> frames_;
  std::unique_ptr<MonitorLog> monitors_;
  double next_frame_ = INFINITY, end_time_ = 0.0;
  double cfd_seconds_ = 0.0, dem_seconds_ = 0.0, transfer_seconds_ = 0.0, server_other_seconds_ = 0.0;
  std::unique_ptr<TimingReport> timing_;  // cfd_timing.csv
  ClientStepTimes times_;
  double step_start_ = 0.0;
  double summary_[WINNOW_DEM_SUMMARY_VALUES] = {};
  cfd::StepStats last_{};
  int dem_link_substeps_ = 0;
  long start_step_ = 0;  // CFD steps done before this run (a restart's)
  std::size_t initial_particles_ = 0;  // the case's spheres (the server holds them)
  std::unique_ptr<FluidCheckpoint> restart_;
  std::string fluid_checkpoint_;
  long fluid_checkpoint_step_ = -1;
};

CoupledRun::CoupledRun(const std::string& case_path, const CoupledRunOptions& o, std::FILE* log)
    : dem_(read_dem_case(case_path)), cfd_(read_cfd_case(case_path)), options_(o), log_(log) {
  // The DEM server reads the spheres itself; this side needs only their count.
  initial_particles_ = dem_.particles.size();
  dem_.particles = HostParticles{};
  dir_ = o.output_directory.empty() ? cfd_.output_directory : o.output_directory;
  end_time_ = o.end_time > 0.0 ? o.end_time : cfd_.end_time;
  std::filesystem::create_directories(dir_);
  fluid_checkpoint_ = (std::filesystem::path(dir_) / fluid_checkpoint_name).string();
  std::vector<std::string> restart_args;
  if (!o.restart_directory.empty()) {
    read_restart(o.restart_directory);
    restart_args = {"--restart", (std::filesystem::path(o.restart_directory) / "checkpoint.wnc").string()};
  }
  dem_link_substeps_ = int(std::ceil(cfd_.solver.time_step / dem_.settings.time_step * (1.0 - 1e-12)));  // Eq. 13
  const std::string binary = o.winnow_binary.empty() ? self_executable() : o.winnow_binary;
  const std::string address_file = (std::filesystem::path(dir_) / "dem_server.address").string();
  std::filesystem::remove(address_file);
  if (const char* problem = gpu_sharing_problem(); *problem) std::fprintf(log_, "warning: %s\n", problem);
  std::vector<std::string> args{binary, "dem", "serve", case_path, "--listen", server_listen_address(dem_), "--address-file",
                                address_file, "-o", dir_, "--end-time", fmt::format("{:.17g}", 2.0 * end_time_ + 1.0),
                                "--progress-end-time", fmt::format("{:.17g}", end_time_)};
  args.insert(args.end(), restart_args.begin(), restart_args.end());
  server_ = std::make_unique<ServerProcess>(args, (std::filesystem::path(dir_) / "dem_server.log").string());
  const std::string address = server_->wait_for_address(address_file, 120.0);
  solver_ = std::make_unique<cfd::FlowSolver>(cfd_.grid, cfd_.boundaries, cfd_.fluid, cfd_.solver);
  if (restart_) {
    try {
      solver_->restore(restart_->flow);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(fmt::format("cannot restart from {}: {} (was it written for this case?)",
                                           (std::filesystem::path(o.restart_directory) / fluid_checkpoint_name).string(),
                                           e.what()));
    }
    start_step_ = restart_->step;
    fluid_checkpoint_step_ = restart_->step;  // already on disk (when the folder is the output's)
    restart_.reset();                          // the solver holds it now
  }
  n_ = cfd_.grid.cells();
  eps_.assign(n_, 1.0);
  source_.assign(n_, Vec3{});
  beta_.assign(n_, 0.0);
  vp_.assign(n_, Vec3{});
  connect(address);
}

void CoupledRun::connect(const std::string& address) {
  winnow_options o;
  winnow_options_init(&o);
  o.client_name = "winnow run (built-in CFD)";
  o.timeout_seconds = dem_.link.timeout;
  o.max_cells = std::int64_t(n_);
  winnow_client* client = nullptr;
  const int connected = winnow_connect(address.c_str(), &o, &client);
  link_.reset(client);  // owned from here, also when the connection failed (it holds the error)
  if (connected != WINNOW_OK)
    throw std::runtime_error(fmt::format("connecting to the DEM server at {}: {}", address, winnow_last_error(client)));
  std::vector<double> centres, volumes;
  mesh_arrays(cfd_.grid, centres, volumes);
  // A restart's MESH is at its checkpoint's step and time: the server
  // refuses a clock that differs from its own checkpoint's (docs/protocol.md).
  if (winnow_send_mesh(link_.get(), start_step_, std::int64_t(n_), centres.data(), volumes.data(), cfd_.solver.time_step,
                       solver_->time(), eps_.data()) != WINNOW_OK)
    throw std::runtime_error(fmt::format("sending the mesh to the DEM server: {}", winnow_last_error(link_.get())));
  // A restarted solver has its void fractions (and their old levels) already.
  if (start_step_ == 0) solver_->set_void_fraction(eps_);
  std::fprintf(log_, "winnow run: case '%s' | fluid %d x %d x %d cells, dt %.4g s | %zu particles | DEM server %s\n",
               dem_.name.c_str(), cfd_.grid.nx(), cfd_.grid.ny(), cfd_.grid.nz(), cfd_.solver.time_step,
               initial_particles_, address.c_str());
  std::fprintf(log_, "output: %s (fluid.pvd, particles.pvd, monitors.csv; DEM server log dem_server.log)\n",
               dir_.c_str());
  if (start_step_ > 0)
    std::fprintf(log_, "resumed from %s at t = %.9g s (CFD step %ld)\n", options_.restart_directory.c_str(),
                 solver_->time(), start_step_);
}

// The fluid side's checkpoint of a restart folder; the DEM side's is read
// by the server. Both must exist, and the grid must be the case's.
void CoupledRun::read_restart(const std::string& dir) {
  const std::filesystem::path d(dir);
  if (!std::filesystem::is_directory(d))
    throw std::runtime_error(fmt::format("--restart {}: not a folder (give the output folder of the run to resume, "
                                         "which holds {} and checkpoint.wnc)", dir, fluid_checkpoint_name));
  if (!std::filesystem::exists(d / "checkpoint.wnc"))
    throw std::runtime_error(fmt::format("--restart {}: no checkpoint.wnc (the DEM server's checkpoint) in it", dir));
  restart_ = std::make_unique<FluidCheckpoint>(read_fluid_checkpoint((d / fluid_checkpoint_name).string()));
  const cfd::Grid& g = cfd_.grid;
  if (restart_->cells[0] != g.nx() || restart_->cells[1] != g.ny() || restart_->cells[2] != g.nz())
    throw std::runtime_error(fmt::format("cannot restart from {}: it was written for {} x {} x {} cells, the case has "
                                         "{} x {} x {} ([cfd] cells)",
                                         (d / fluid_checkpoint_name).string(), restart_->cells[0], restart_->cells[1],
                                         restart_->cells[2], g.nx(), g.ny(), g.nz()));
  const long steps = long(std::ceil(end_time_ / cfd_.solver.time_step - 1e-9));
  if (restart_->step >= steps)
    throw std::runtime_error(fmt::format("--restart {}: its checkpoint is at t = {:.6g} s (CFD step {}), at or past the "
                                         "end time {:.6g} s: give a later --end-time (or [simulation] end_time)",
                                         dir, restart_->flow.time, restart_->step, end_time_));
}

// After CFD step `step`; the DEM server writes its own after the same step
// (the same [output] checkpoint_interval rule, and at the end).
void CoupledRun::write_fluid_checkpoint_now(long step) {
  if (step == fluid_checkpoint_step_) return;
  FluidCheckpoint c;
  c.step = step;
  c.cells[0] = cfd_.grid.nx();
  c.cells[1] = cfd_.grid.ny();
  c.cells[2] = cfd_.grid.nz();
  c.flow = solver_->save();
  write_fluid_checkpoint(fluid_checkpoint_, c);
  fluid_checkpoint_step_ = step;
}

// The fluid fields at the end of step - 1 out; the particles advance through
// step; their void fraction and momentum exchange come back for the fluid's
// step (He et al. 2020, Fig. 2).
void CoupledRun::exchange(long step) {
  double t = monotonic_seconds();
  solver_->coupling_fields(u_, grad_u_, grad_p_);
  times_.call = monotonic_seconds();
  times_.prepare = times_.call - t;
  if (winnow_exchange(link_.get(), step, cfd_.fluid.density, cfd_.fluid.viscosity, cfd_.solver.time_step,
                      doubles(u_), doubles(grad_u_), doubles(grad_p_), eps_.data(), doubles(source_), beta_.data(),
                      doubles(vp_)) != WINNOW_OK)
    throw std::runtime_error(fmt::format("CFD step {}: {}", step, winnow_last_error(link_.get())));
  if (winnow_dem_summary(link_.get(), summary_) != WINNOW_OK)
    throw std::runtime_error("the DEM server sent no summary (it must grant DEM_SUMMARY)");
  winnow_exchange_timings(link_.get(), times_.exchange);
  t = monotonic_seconds();
  solver_->set_void_fraction(eps_);
  solver_->set_particle_momentum(source_, beta_, u_);
  times_.apply = monotonic_seconds() - t;
  // The server's step is inside the wait; the rest of the wait is its
  // reading, decoding and encoding (dem_timing.csv has the detail).
  const double* e = times_.exchange;
  dem_seconds_ += summary_[WINNOW_SUMMARY_DEM_SECONDS];
  server_other_seconds_ += std::max(0.0, e[WINNOW_TIMING_WAIT] - summary_[WINNOW_SUMMARY_DEM_SECONDS]);
  transfer_seconds_ += times_.prepare + times_.apply + e[WINNOW_TIMING_ENCODE] + e[WINNOW_TIMING_SEND] +
                       e[WINNOW_TIMING_RECEIVE] + e[WINNOW_TIMING_DECODE];
}

void CoupledRun::record_step(long step) {
  const double* e = times_.exchange;
  timing_->row(step, monotonic_seconds() - step_start_,
               {times_.prepare, e[WINNOW_TIMING_ENCODE], e[WINNOW_TIMING_SEND], e[WINNOW_TIMING_WAIT],
                e[WINNOW_TIMING_RECEIVE], e[WINNOW_TIMING_DECODE], times_.apply, times_.cfd, times_.output},
               {times_.call + e[WINNOW_TIMING_ENCODE], times_.call + e[WINNOW_TIMING_ENCODE] + e[WINNOW_TIMING_SEND]});
  times_ = ClientStepTimes{};
  step_start_ = monotonic_seconds();
}

// This side's report, then the whole step's from both sides' (the server
// has ended, so its report is complete).
void CoupledRun::write_timing_reports() const {
  const std::filesystem::path d(dir_);
  const std::map<std::string, double> facts = {{"particles", summary_[WINNOW_SUMMARY_PARTICLES]},
                                                {"cells", double(n_)},
                                                {"dem_substeps", double(dem_link_substeps_)},
                                                {"cfd_peak_resident_bytes", double(peak_resident_bytes())}};
  timing_->write_summary((d / "cfd_timing.json").string(), facts);
  try {
    merge_coupled_timing((d / "cfd_timing.csv").string(), (d / "dem_timing.csv").string(),
                         (d / "timing.csv").string(), (d / "timing.json").string(), facts);
    std::fprintf(log_, "timing report: %s (per CFD step: timing.csv)\n", (d / "timing.json").c_str());
  } catch (const std::exception& e) {
    std::fprintf(log_, "winnow run: no combined timing report: %s\n", e.what());
  }
}

void CoupledRun::write_output(long step, bool force) {
  const double t = solver_->time(), dt = cfd_.solver.time_step;
  monitors_->row(measure_monitors(t, cfd_.grid, solver_->pressure(), eps_, summary_, cfd_.fluid.density,
                                  cfd_.fluid.gravity.z));
  if (force || t >= next_frame_ - 0.5 * dt) {
    frames_->write(t, *solver_);
    next_frame_ = next_multiple(cfd_.output_interval, t, dt);
  }
  (void)step;
}

// Shares of the wall time: the CFD solve, the DEM server's step (DEM and
// coupling maths), the transfer (this side's copies, encoding and socket
// time) and the server's own I/O (its reading, decoding and encoding,
// inside this side's wait for the results).
std::string CoupledRun::status() const {
  const double total = cfd_seconds_ + dem_seconds_ + transfer_seconds_ + server_other_seconds_;
  const auto pct = [&](double s) { return total > 0 ? 100.0 * s / total : 0.0; };
  return fmt::format("{:.0f} particles | {} DEM sub-steps/step | CFD {:.0f}% DEM {:.0f}% transfer {:.0f}% server "
                     "I/O {:.0f}% | pressure {} it, res {:.1e}",
                     summary_[WINNOW_SUMMARY_PARTICLES], dem_link_substeps_, pct(cfd_seconds_), pct(dem_seconds_),
                     pct(transfer_seconds_), pct(server_other_seconds_), last_.pressure_iterations,
                     last_.pressure_residual);
}

CoupledRunSummary CoupledRun::run() {
  StopSignals signals;
  const double t0 = solver_->time();
  frames_ = std::make_unique<FluidFrames>(dir_, t0);
  monitors_ = std::make_unique<MonitorLog>((std::filesystem::path(dir_) / "monitors.csv").string(), t0);
  const double dt = cfd_.solver.time_step;
  const long steps = long(std::ceil(end_time_ / dt - 1e-9));
  Progress progress(end_time_, cfd_.progress_interval, log_, t0, start_step_);
  next_frame_ = next_multiple(cfd_.output_interval, t0, dt);
  // The DEM server's rule, on the same clock: both sides checkpoint after
  // the same CFD step.
  double next_checkpoint = next_multiple(dem_.output.checkpoint_interval, t0, dt);
  if (start_step_ == 0) frames_->write(0.0, *solver_);
  timing_ = std::make_unique<TimingReport>((std::filesystem::path(dir_) / "cfd_timing.csv").string(),
                                           kClientTimingParts, std::vector<std::string>{"send_start", "send_end"});
  step_start_ = monotonic_seconds();
  CoupledRunSummary r;
  r.first_step = start_step_ + 1;
  long k = start_step_;
  for (long next = start_step_ + 1; next <= steps && !g_stop; ++next) {
    k = next;
    exchange(k);
    double t = monotonic_seconds();
    last_ = solver_->step();
    times_.cfd = monotonic_seconds() - t;
    r.max_mass_imbalance = std::max(r.max_mass_imbalance, last_.mass_imbalance);
    cfd_seconds_ += times_.cfd;
    r.cfd_steps = k - start_step_;
    t = monotonic_seconds();
    write_output(k, k == steps);
    if (solver_->time() >= next_checkpoint - 0.5 * dt) {
      write_fluid_checkpoint_now(k);
      next_checkpoint = next_multiple(dem_.output.checkpoint_interval, solver_->time(), dt);
    }
    times_.output = monotonic_seconds() - t;
    if (progress.due()) progress.update(solver_->time(), k, status());
    record_step(k);
  }
  r.interrupted = g_stop != 0;
  if (r.interrupted) {
    frames_->write(solver_->time(), *solver_);
    std::fprintf(log_, "\nwinnow run: stopped at t = %.6g s; ending the DEM side (it writes its checkpoint)\n",
                 solver_->time());
  }
  // The DEM server writes its checkpoint as it ends, after the same step.
  write_fluid_checkpoint_now(k);
  const int rc = winnow_close(link_.release());
  r.server_status = server_->wait(60.0);
  progress.finish(solver_->time(), k, status());
  r.sim_time = solver_->time();
  r.wall_seconds = progress.elapsed();
  write_timing_reports();
  if (rc != WINNOW_OK || r.server_status != 0)
    throw std::runtime_error(fmt::format("the DEM server ended with status {}; its log ends:\n{}", r.server_status,
                                         server_->log_tail(10)));
  std::fprintf(log_, "checkpoints: %s and %s (after CFD step %ld; `winnow run %s --restart %s` resumes)\n",
               fluid_checkpoint_.c_str(), (std::filesystem::path(dir_) / "checkpoint.wnc").c_str(), k,
               dem_.file.c_str(), dir_.c_str());
  return r;
}

void plot_monitors(const std::string& dir, std::FILE* log) {
  const std::string script = std::string(WINNOW_SOURCE_DIR) + "/scripts/plot_monitors.py";
  // Debian's interpreter first: python3-matplotlib (installed by scripts/setup)
  // belongs to it, and a python3 earlier on PATH (a virtualenv) may lack it.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = fmt::format("{} '{}' '{}/monitors.csv' '{}' 2>&1", python, script, dir, dir);
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(log, "winnow run: could not plot the monitors (needs python3-matplotlib): %s\n", cmd.c_str());
}

}  // namespace

CoupledRunSummary run_coupled_case(const std::string& case_path, const CoupledRunOptions& options, std::FILE* log) {
  CoupledRun run(case_path, options, log);
  const CoupledRunSummary r = run.run();
  const std::string dir = options.output_directory.empty() ? read_cfd_case(case_path).output_directory
                                                           : options.output_directory;
  if (options.plots) plot_monitors(dir, log);
  std::fprintf(log, "done: %ld CFD steps to t = %.6g s in %.1f s%s; peak memory %s (the DEM server's: the end of "
                    "dem_server.log)\n",
               r.cfd_steps, r.sim_time, r.wall_seconds, r.interrupted ? " (interrupted)" : "",
               format_bytes(double(peak_resident_bytes())).c_str());
  return r;
}

}  // namespace winnow
