#include "server/dem_server.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/device_memory.hpp"
#include "core/memory_usage.hpp"
#include "core/stage_timer.hpp"
#include "coupling/fluid_coupling.hpp"
#include "dem/unstable_state.hpp"
#include "formats/atomic_file.hpp"
#include "formats/checkpoint.hpp"
#include "formats/frame_writer.hpp"
#include "formats/instability_advice.hpp"
#include "formats/outlet_log.hpp"
#include "formats/wall_load_log.hpp"
#include "formats/placement_check.hpp"
#include "formats/progress.hpp"
#include "formats/timing_report.hpp"
#include "link/token.h"
#include "server/link_connection.hpp"
#include "winnow/client.h"

namespace winnow {

namespace {

// What WELCOME calls the server: the command and the project's version.
const std::string& server_name() {
  static const std::string name = std::string("winnow dem serve ") + winnow_version();
  return name;
}
constexpr std::uint32_t kMaxParts = 4096;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles (the wire layout)");
static_assert(sizeof(Mat3) == 9 * sizeof(double), "Mat3 must be nine packed doubles (the wire layout)");

// Where the server's time between two CFD steps went, besides the DEM and
// coupling parts (DemTimings, CouplingTimings): the columns of
// dem_timing.csv (docs/performance.md, "Timing reports").
struct ServerStepTimes {
  double wait = 0.0;      // for the first byte of each message: the CFD side at work
  double receive = 0.0;   // reading the messages off the sockets
  double decode = 0.0;    // checking FIELDS and gathering the parts' cells
  double upload = 0.0;    // checking the fields and copying them to the device
  double download = 0.0;  // the cell results to the host
  double encode = 0.0;    // building RESULTS
  double send = 0.0;      // writing them to the sockets
  double diagnostics = 0.0;  // the DEM summary RESULTS carry (energy, momentum)
  double output = 0.0;    // frames, checkpoints, outlet rows, progress
  double busy_start = 0.0, busy_end = 0.0;  // instants: decoding FIELDS began, sending RESULTS began
};

const std::vector<std::string> kServerTimingParts = {
    "exchange.wait",   "exchange.receive",    "exchange.decode",
    "exchange.upload", "dem.neighbour_list",  "dem.pair_forces",
    "dem.wall_forces_and_sum", "dem.integration", "dem.insertion",
    "dem.outlets",     "coupling.particle_void_fraction", "coupling.fluid_force",
    "coupling.cells",  "dem.diagnostics",     "exchange.download", "exchange.encode",
    "exchange.send",   "output"};

// One connection of the CFD client: its part of the mesh.
struct Part {
  LinkConnection link;
  std::uint32_t index = 0;
  std::uint64_t offset = 0, cells = 0;  // its cells in the server's mesh
};

// Equal-length strings compared without an early exit (no timing leak).
bool same_secret(const std::string& a, const char* b, std::size_t b_length) {
  unsigned char diff = a.size() == b_length ? 0 : 1;
  for (std::size_t i = 0; i < b_length; ++i) diff |= static_cast<unsigned char>(a[i % (a.size() + 1)] ^ b[i]);
  return diff == 0 && a.size() == b_length;
}

class DemServer {
 public:
  DemServer(DemCase& c, const ServeOptions& o, std::FILE* log);
  ~DemServer() {
    if (listening_) winnow_listener_close(&listener_);
  }
  DemServer(const DemServer&) = delete;
  DemServer& operator=(const DemServer&) = delete;
  int run();

 private:
  void open_listener();
  void accept_parts();
  Part greet(int fd, bool first);
  void check_hello(Part& p, bool first);
  void receive_mesh(std::vector<ReceivedMessage>& messages);
  void handle_fields(std::int64_t step, std::vector<ReceivedMessage>& messages);
  void advance_with(std::int64_t step, const FluidState& f, double dt);
  void send_results(std::int64_t step);
  void check_results(std::int64_t step) const;
  void fill_summary(int substeps, double seconds);
  void send_all_empty(std::uint16_t type, std::int64_t step, const char* what);
  std::vector<ReceivedMessage> receive_all(const std::string& waiting_for);
  void write_output(bool force_checkpoint);
  void write_checkpoint_now();
  void write_frame();
  void restore(const std::string& file);
  bool end_time_reached() const;
  void start_step_clock();
  void write_timing_summary();
  void record_step(std::int64_t step);

  DemCase& case_;  // its spheres go to the system (sys_)
  CaseMotion motion_;  // taken before: what an unstable run's advice needs of them
  ServeOptions options_;
  std::FILE* log_;
  std::string dir_, checkpoint_;
  double end_time_;
  std::string token_;
  std::vector<std::string> placement_warnings_;  // of the case's spheres, logged by run() on a fresh start
  DemSystem sys_;
  std::unique_ptr<FluidCoupling> coupling_;
  winnow_listener listener_{};
  bool listening_ = false;
  std::vector<Part> parts_;
  std::uint32_t expected_parts_ = 1;
  long refused_ = 0;  // connections refused while waiting for the parts
  long start_step_ = 0;  // the DEM step the server started from (0, or a restart's)
  // The largest gas speed |u| of the FIELDS being served (m/s), for the
  // advice of a step that fails; fastest_gas_ keeps it past the step.
  double fastest_gas() const;
  const std::vector<Vec3>* gas_velocity_ = nullptr;
  double fastest_gas_ = 0.0;
  std::uint32_t capabilities_ = 0;
  std::uint64_t cells_ = 0;
  std::int64_t last_step_ = 0;
  // The DEM step of the last frame and checkpoint written: an OUTPUT
  // request at a frame time, or the end of a run just after one, would
  // otherwise write the same state twice (a duplicate frame in
  // particles.pvd, a second copy of a checkpoint that may be gigabytes).
  long frame_step_ = -1, checkpoint_step_ = -1;
  double fluid_dt_ = 0.0;
  std::unique_ptr<FrameWriter> frames_;
  std::unique_ptr<Progress> progress_;
  std::unique_ptr<OutletLog> outlet_log_;
  std::unique_ptr<WallLoadLog> wall_load_log_;
  double next_frame_ = INFINITY, next_checkpoint_ = INFINITY, next_outlet_row_ = INFINITY;
  double next_wall_load_row_ = INFINITY;
  CellCouplingResult::Host results_;  // the last RESULTS' arrays, kept between steps
  FluidState fields_;                 // the last FIELDS' arrays, kept between steps
  double summary_[WINNOW_DEM_SUMMARY_VALUES] = {};
  TransferCounters step_copies_;  // host<->device copies of the CFD steps served
  long copied_steps_ = 0;
  std::unique_ptr<TimingReport> timing_;  // dem_timing.csv
  double step_start_ = 0.0;               // where the current row's interval began
  ServerStepTimes times_;                 // of the current row so far
  DemTimings dem_before_;
  CouplingTimings coupling_before_;
};

DemServer::DemServer(DemCase& c, const ServeOptions& o, std::FILE* log)
    : case_(c), motion_(case_motion(c)), options_(o), log_(log),
      dir_(o.output_directory.empty() ? c.output.directory : o.output_directory),
      checkpoint_((std::filesystem::path(dir_) / "checkpoint.wnc").string()),
      end_time_(o.end_time > 0.0 ? o.end_time : c.end_time), token_(server_token()),
      placement_warnings_(placement_warnings(c)),
      sys_(std::move(c.particles), c.walls, c.materials, c.overrides, c.settings) {
  if (options_.listen.empty()) options_.listen = c.link.listen;
  // The case's DEM step bounds the sub-steps (Eq. 13), so the coupling is
  // made before a checkpoint replaces the step.
  coupling_ = std::make_unique<FluidCoupling>(sys_, c.coupling);
  sys_.enable_timing(true);  // the timing report's parts (one device sync each)
  coupling_->enable_timing(true);
  if (!options_.restart_file.empty()) restore(options_.restart_file);
  frames_ = std::make_unique<FrameWriter>(dir_, sys_.time());
  if (!c.outlet_names.empty())
    outlet_log_ = std::make_unique<OutletLog>((std::filesystem::path(dir_) / "outlets.csv").string(), c.outlet_names,
                                              sys_.outlet_totals(), sys_.time());
  if (c.output.wall_load_interval > 0.0) {
    sys_.keep_wall_load(true);
    wall_load_log_ = std::make_unique<WallLoadLog>((std::filesystem::path(dir_) / "wall_load.csv").string(),
                                                   sys_.wall_impulse(), sys_.time());
  }
}

// A coupled DEM steps at the CFD step over the sub-steps, not at the case's
// own step, so the checkpoint's step is taken as it is; MESH sets it again
// from the CFD step.
void DemServer::restore(const std::string& file) {
  try {
    const DemState state = read_checkpoint(file);
    sys_.set_time_step(state.time_step);
    sys_.restore(state);
    coupling_->restore(state.fluid);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(fmt::format("cannot restart from {}: {}", file, e.what()));
  }
  std::fprintf(log_, "restarted from %s at t = %.6g s (step %ld)\n", file.c_str(), sys_.time(), sys_.step_count());
}

void DemServer::open_listener() {
  winnow_address address{};
  winnow_wire_error err{};
  if (winnow_parse_address(options_.listen.c_str(), &address, &err) != WINNOW_OK)
    throw std::runtime_error(fmt::format("[link] listen: {}", err.text));
  if (!winnow_address_is_loopback(&address) && token_.empty())
    throw std::runtime_error(fmt::format(
        "listening on {} reaches beyond this machine, so clients must prove they hold a shared secret: set "
        "WINNOW_TOKEN (or WINNOW_TOKEN_FILE, a file holding it) for the server and the client, or listen on "
        "loopback (tcp://127.0.0.1:PORT, unix:PATH)",
        options_.listen));
  if (winnow_listen(options_.listen.c_str(), &listener_, &err) != WINNOW_OK)
    throw std::runtime_error(fmt::format("cannot listen on {}: {}", options_.listen, err.text));
  listening_ = true;
  std::fprintf(log_, "listening on %s%s\n", listener_.text, token_.empty() ? "" : " (token required)");
  std::fflush(log_);
  if (!options_.address_file.empty()) write_file_atomically(options_.address_file, std::string(listener_.text) + "\n", Durability::buffered);
}

// The client's name as the log shows it: control characters (a terminal
// escape sequence, a newline that would forge a log line; C0, DEL and the
// C1 controls U+0080-U+009F, two bytes in UTF-8, which the decoder has
// checked the name is) become '?'.
std::string part_name(const winnow_msg_hello& h) {
  std::string name;
  for (std::uint32_t i = 0; i < h.name_length; ++i) {
    const unsigned char c = static_cast<unsigned char>(h.name[i]);
    const bool c1 = c == 0xC2 && i + 1 < h.name_length && static_cast<unsigned char>(h.name[i + 1]) < 0xA0;
    if (c < 0x20 || c == 0x7f || c1) {
      name += '?';
      i += c1 ? 1 : 0;
    } else {
      name += char(c);
    }
  }
  return fmt::format("client '{}' (part {} of {})", name, h.part, h.parts);
}

// Reads and checks the HELLO, fixes or checks the part count and
// capabilities, answers WELCOME.
void DemServer::check_hello(Part& p, bool first) {
  const ReceivedMessage m = p.link.receive("HELLO");
  if (m.header.type != WINNOW_MSG_HELLO)
    throw LinkError(WINNOW_ERR_PROTOCOL, fmt::format("expected HELLO from a new client, got {}",
                                                     winnow_message_name(m.header.type)));
  winnow_msg_hello h{};
  winnow_wire_error err{};
  if (int rc = winnow_wire_decode_hello(m.payload, m.header.length, &h, &err))
    throw LinkError(rc, fmt::format("a malformed HELLO: {}", err.text));
  p.link.set_peer(part_name(h));
  if (!token_.empty() && !same_secret(token_, h.token, h.token_length))
    throw LinkError(WINNOW_ERR_AUTH, fmt::format("{} sent {} token: set WINNOW_TOKEN (or WINNOW_TOKEN_FILE) to "
                                                 "the server's secret",
                                                 p.link.peer(), h.token_length ? "a wrong" : "no"));
  if (h.parts < 1 || h.parts > kMaxParts || h.part >= h.parts)
    throw LinkError(WINNOW_ERR_DATA, fmt::format("{}: part must lie in [0, parts) and parts in [1, {}]",
                                                 p.link.peer(), kMaxParts));
  if (first) {
    capabilities_ = h.capabilities & (WINNOW_CAP_IMPLICIT_DRAG | WINNOW_CAP_DEM_SUMMARY);
    expected_parts_ = h.parts;
  } else if (h.parts != expected_parts_ ||
             (h.capabilities & (WINNOW_CAP_IMPLICIT_DRAG | WINNOW_CAP_DEM_SUMMARY)) != capabilities_) {
    throw LinkError(WINNOW_ERR_DATA, fmt::format("{} disagrees with the first connection on the part count ({}) "
                                                 "or the capabilities",
                                                 p.link.peer(), expected_parts_));
  }
  for (const Part& q : parts_)
    if (q.index == h.part)
      throw LinkError(WINNOW_ERR_DATA, fmt::format("{}: part {} is already connected", p.link.peer(), h.part));
  p.index = h.part;
  winnow_msg_welcome w{capabilities_, server_name().c_str(), std::uint32_t(server_name().size())};
  winnow_wire_message out;
  winnow_wire_encode_welcome(&w, &out);
  p.link.send(out, "WELCOME");
}

// HELLO → checks → WELCOME. The first connection fixes the part count and
// capabilities; the others must agree.
Part DemServer::greet(int fd, bool first) {
  // Until WELCOME, nothing longer than a HELLO (or an ERROR) is read, so an
  // unauthenticated peer cannot make the server allocate more; then FIELDS,
  // the longest message a client sends, bounds every length.
  const std::uint64_t greeting = std::max<std::uint64_t>(24 + WINNOW_WIRE_MAX_TOKEN + WINNOW_WIRE_MAX_NAME,
                                                         8 + WINNOW_WIRE_MAX_TEXT);
  Part p{LinkConnection(fd, case_.link.timeout, greeting)};
  try {
    check_hello(p, first);
  } catch (const LinkError& e) {
    p.link.send_error(e.code(), e.what());  // the client learns why (it is not in parts_ yet)
    throw;
  }
  p.link.set_max_payload(winnow_wire_fields_size(std::uint64_t(case_.link.max_cells)));
  std::fprintf(log_, "%s connected\n", p.link.peer().c_str());
  return p;
}

// Until every part has connected: a connection that fails its greeting (a
// port scan, garbage, a wrong token, a HELLO that disagrees with the first
// part) is answered with an ERROR, logged and dropped, and the server goes
// on listening; the wait for each part stays bounded by [link] timeout,
// stray connections included.
void DemServer::accept_parts() {
  expected_parts_ = 1;
  double deadline = winnow_monotonic_seconds() + case_.link.timeout;
  while (parts_.size() < expected_parts_) {
    int fd = -1;
    winnow_wire_error err{};
    const double left = std::max(deadline - winnow_monotonic_seconds(), 1e-3);
    if (int rc = winnow_accept(&listener_, left, &fd, &err))
      throw LinkError(rc, fmt::format("waiting for {} to connect on {}: {}{}",
                                      parts_.empty() ? std::string("a CFD client")
                                                     : fmt::format("part {} of {}", parts_.size(), expected_parts_),
                                      listener_.text, err.text,
                                      refused_ ? fmt::format(" ({} connection(s) refused meanwhile)", refused_) : ""));
    try {
      parts_.push_back(greet(fd, parts_.empty()));
      deadline = winnow_monotonic_seconds() + case_.link.timeout;
    } catch (const LinkError& e) {
      ++refused_;
      std::fprintf(log_, "refused a connection (%s): %s\n", winnow_status_name(e.code()), e.what());
      std::fflush(log_);
      if (parts_.empty()) {  // what a refused first HELLO announced does not count
        expected_parts_ = 1;
        capabilities_ = 0;
      }
    }
  }
  std::sort(parts_.begin(), parts_.end(), [](const Part& a, const Part& b) { return a.index < b.index; });
}

// The next message from every part, in part order (they must all be of one
// type: the parts of one mesh move in step).
std::vector<ReceivedMessage> DemServer::receive_all(const std::string& waiting_for) {
  std::vector<ReceivedMessage> out;
  for (Part& p : parts_) {
    out.push_back(p.link.receive(waiting_for));
    times_.wait += out.back().waited;
    times_.receive += out.back().read;
    if (out.back().header.type != out.front().header.type)
      throw LinkError(WINNOW_ERR_PROTOCOL,
                      fmt::format("{} sent {} where part {} sent {}", p.link.peer(),
                                  winnow_message_name(out.back().header.type), parts_.front().index,
                                  winnow_message_name(out.front().header.type)));
  }
  return out;
}

void DemServer::receive_mesh(std::vector<ReceivedMessage>& messages) {
  FluidMesh mesh;
  double dt = 0.0, start = 0.0;
  const std::int64_t step = messages.front().header.step;
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    winnow_msg_mesh m{};
    winnow_wire_error err{};
    const std::uint64_t room = std::uint64_t(case_.link.max_cells) - mesh.size();
    if (int rc = winnow_wire_decode_mesh(messages[k].payload, messages[k].header.length, room, &m, &err))
      throw LinkError(rc, fmt::format("a malformed MESH from {}: {} ([link] max_cells is {})", parts_[k].link.peer(),
                                      err.text, case_.link.max_cells));
    if (k == 0) {
      dt = m.time_step;
      start = m.start_time;
    } else if (m.time_step != dt || m.start_time != start || messages[k].header.step != step) {
      throw LinkError(WINNOW_ERR_DATA, fmt::format("{} sent a MESH whose step, time step or start time differs "
                                                   "from part {}'s",
                                                   parts_[k].link.peer(), parts_.front().index));
    }
    parts_[k].offset = mesh.size();
    parts_[k].cells = m.cells;
    for (std::uint64_t c = 0; c < m.cells; ++c) {
      mesh.centres.push_back({m.centres[3 * c], m.centres[3 * c + 1], m.centres[3 * c + 2]});
      mesh.volumes.push_back(m.volumes[c]);
    }
  }
  if (!(dt > 0.0) || !std::isfinite(dt) || !std::isfinite(start))
    throw LinkError(WINNOW_ERR_DATA, fmt::format("MESH: the time step ({}) must be positive and the start time "
                                                 "({}) finite",
                                                 dt, start));
  if (std::fabs(start - sys_.time()) > 0.5 * dt)
    throw LinkError(WINNOW_ERR_DATA, fmt::format(
        "MESH: the CFD clock is at {:.9g} s but the DEM is at {:.9g} s; start both from the same time (a "
        "restarted DEM continues from its checkpoint's time)",
        start, sys_.time()));
  try {
    coupling_->set_mesh(mesh, dt);
  } catch (const std::invalid_argument& e) {
    throw LinkError(WINNOW_ERR_DATA, fmt::format("MESH: {}", e.what()));
  }
  cells_ = mesh.size();
  fluid_dt_ = dt;
  last_step_ = step;
  std::fprintf(log_, "mesh: %zu cells from %zu connection(s), CFD step %.4g s = %d DEM sub-steps of %.4g s\n",
               mesh.size(), parts_.size(), dt, coupling_->substeps(), sys_.time_step());
  fill_summary(0, 0.0);
  send_results(step);
}

// The DEM summary RESULTS carry with WINNOW_CAP_DEM_SUMMARY (client.h).
void DemServer::fill_summary(int substeps, double seconds) {
  const Diagnostics d = sys_.diagnostics();
  const Vec3 v = d.mass > 0.0 ? (1.0 / d.mass) * d.momentum : Vec3{};
  const double values[WINNOW_DEM_SUMMARY_VALUES] = {double(sys_.particles().size()), d.kinetic_energy, v.x, v.y, v.z,
                                                     d.mass, double(substeps), seconds};
  std::copy(values, values + WINNOW_DEM_SUMMARY_VALUES, summary_);
}

// What leaves the server is physical: every void fraction in [0, 1] and
// finite, every source finite. A cell with more solid than its volume
// means particles the mesh does not cover: each particle counts in its
// nearest cell, so a bed partly outside the mesh piles into the boundary
// cells. The server stops rather than send it.
double DemServer::fastest_gas() const {
  if (!gas_velocity_) return fastest_gas_;
  double fastest = 0.0;
  for (const Vec3& u : *gas_velocity_) fastest = std::max(fastest, std::hypot(u.x, u.y, u.z));
  return fastest;
}

void DemServer::check_results(std::int64_t step) const {
  const CellCouplingResult::Host& r = results_;
  for (std::size_t c = 0; c < r.void_fraction.size(); ++c) {
    const double e = r.void_fraction[c];
    const bool finite = std::isfinite(e) && std::isfinite(r.source[c].x) && std::isfinite(r.source[c].y) &&
                        std::isfinite(r.source[c].z);
    if (finite && e >= 0.0) continue;
    std::size_t k = 0;
    while (k + 1 < parts_.size() && c >= parts_[k + 1].offset) ++k;
    const std::string where = fmt::format("cell {} of {} (part {}'s cell {})", c, r.void_fraction.size(),
                                          parts_[k].index, c - parts_[k].offset);
    if (!finite)
      throw LinkError(WINNOW_ERR_SERVER, fmt::format("step {}: the coupling results of {} are not finite (void "
                                                     "fraction {}); the DEM state has gone non-finite: {}",
                                                     step, where, e, instability_advice(case_, motion_, fastest_gas())));
    throw LinkError(WINNOW_ERR_DATA,
                    fmt::format("step {}: {} holds more solid than its volume (void fraction {:.4g}). Most likely "
                                "particles lie outside the CFD mesh, and each counts in its nearest cell: the mesh "
                                "must cover every particle (extend it, or remove the particles that leave it with an "
                                "[[outlet]]); or the cells are too small for the particles ([coupling] cell_mode, "
                                "docs/case-file.md)",
                                step, where, e));
  }
}

void DemServer::send_results(std::int64_t step) {
  double t = monotonic_seconds();
  coupling_->cell_results().download_into(results_);
  times_.download += monotonic_seconds() - t;
  check_results(step);
  for (Part& p : parts_) {
    winnow_msg_results r{};
    r.cells = p.cells;
    r.time = sys_.time();
    r.implicit_drag = (capabilities_ & WINNOW_CAP_IMPLICIT_DRAG) != 0;
    r.void_fraction = results_.void_fraction.data() + p.offset;
    r.source = &results_.source[p.offset].x;
    r.drag_coefficient = results_.drag_coefficient.data() + p.offset;
    r.particle_velocity = &results_.particle_velocity[p.offset].x;
    r.dem_summary = (capabilities_ & WINNOW_CAP_DEM_SUMMARY) != 0;
    r.summary = summary_;
    t = monotonic_seconds();
    winnow_wire_message m;
    winnow_wire_encode_results(step, &r, &m);
    const std::string what = fmt::format("RESULTS of step {}", step);
    const double t1 = monotonic_seconds();
    if (&p == &parts_.front()) times_.busy_end = t1;
    p.link.send(m, what);
    times_.encode += t1 - t;
    times_.send += monotonic_seconds() - t1;
  }
}

void DemServer::handle_fields(std::int64_t step, std::vector<ReceivedMessage>& messages) {
  double t = monotonic_seconds();
  times_.busy_start = t;
  FluidState& f = fields_;  // kept between steps: resizing to the same count allocates nothing
  double dt = 0.0;
  f.velocity.resize(cells_);
  f.velocity_gradient.resize(cells_);
  f.pressure_gradient.resize(cells_);
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const Part& p = parts_[k];
    winnow_msg_fields m{};
    winnow_wire_error err{};
    if (messages[k].header.step != step)
      throw LinkError(WINNOW_ERR_PROTOCOL, fmt::format("{} sent FIELDS of step {}, expected step {}", p.link.peer(),
                                                       messages[k].header.step, step));
    if (int rc = winnow_wire_decode_fields(messages[k].payload, messages[k].header.length, p.cells, &m, &err))
      throw LinkError(rc, fmt::format("a malformed FIELDS of step {} from {}: {}", step, p.link.peer(), err.text));
    if (m.cells != p.cells)
      throw LinkError(WINNOW_ERR_DATA, fmt::format("FIELDS of step {} from {} hold {} cells; its MESH had {}", step,
                                                   p.link.peer(), m.cells, p.cells));
    if (k == 0) {
      f.density = m.density;
      f.viscosity = m.viscosity;
      dt = m.time_step;
    } else if (m.density != f.density || m.viscosity != f.viscosity || m.time_step != dt) {
      throw LinkError(WINNOW_ERR_DATA, fmt::format("FIELDS of step {} from {}: density, viscosity or time step "
                                                   "differ from part {}'s",
                                                   step, p.link.peer(), parts_.front().index));
    }
    std::copy(m.velocity, m.velocity + 3 * p.cells, &f.velocity[p.offset].x);
    std::copy(m.velocity_gradient, m.velocity_gradient + 9 * p.cells, &f.velocity_gradient[p.offset].m[0]);
    std::copy(m.pressure_gradient, m.pressure_gradient + 3 * p.cells, &f.pressure_gradient[p.offset].x);
  }
  times_.decode += monotonic_seconds() - t;
  // The gas speed an unstable step's advice names is looked up only if the
  // step fails (fastest_gas()): not a pass over every cell every step.
  gas_velocity_ = &f.velocity;
  struct Forget {
    const std::vector<Vec3>*& fields;
    ~Forget() { fields = nullptr; }
  } forget{gas_velocity_};
  try {
    advance_with(step, f, dt);
  } catch (const UnstableStateError&) {
    fastest_gas_ = fastest_gas();  // run() reports it once these fields are gone
    throw;
  }
}

// The CFD step of handle_fields once its fields are decoded: the fields
// in, the DEM sub-steps, the results out.
void DemServer::advance_with(std::int64_t step, const FluidState& f, double dt) {
  double t = monotonic_seconds();
  // The first field recomputes the forces: DEM and coupling work, reported
  // as such.
  const double work_before = sys_.timings().total() + coupling_->timings().total();
  const TransferCounters copies_before = transfer_counters();
  try {
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw std::invalid_argument(fmt::format("the time step {} must be a positive number", dt));
    if (dt != fluid_dt_) coupling_->set_time_step(dt);
    fluid_dt_ = dt;
    coupling_->set_fluid(f);
  } catch (const std::invalid_argument& e) {
    throw LinkError(WINNOW_ERR_DATA, fmt::format("FIELDS of step {}: {}", step, e.what()));
  }
  times_.upload += monotonic_seconds() - t - (sys_.timings().total() + coupling_->timings().total() - work_before);
  t = monotonic_seconds();
  coupling_->advance();
  const double advanced = monotonic_seconds() - t;
  timed(true, times_.diagnostics, [&] { fill_summary(coupling_->substeps(), advanced); });
  last_step_ = step;
  send_results(step);
  step_copies_ = step_copies_ + (transfer_counters() - copies_before);
  ++copied_steps_;
}

void DemServer::send_all_empty(std::uint16_t type, std::int64_t step, const char* what) {
  for (Part& p : parts_) {
    winnow_wire_message m;
    winnow_wire_encode_empty(type, step, &m);
    p.link.send(m, what);
  }
}

// A row covers the interval from the end of the last one: nothing the
// server does between two steps falls outside the report.
void DemServer::start_step_clock() {
  step_start_ = monotonic_seconds();
  times_ = ServerStepTimes{};
  dem_before_ = sys_.timings();
  coupling_before_ = coupling_->timings();
}

void DemServer::record_step(std::int64_t step) {
  const DemTimings& d = sys_.timings();
  const CouplingTimings& c = coupling_->timings();
  const DemTimings& d0 = dem_before_;
  const CouplingTimings& c0 = coupling_before_;
  const ServerStepTimes& s = times_;
  // The force hook (fluid forces) is timed by the coupling, in its parts.
  timing_->row(step, monotonic_seconds() - step_start_,
               {s.wait, s.receive, s.decode, s.upload, d.neighbour_list - d0.neighbour_list,
                d.pair_forces - d0.pair_forces, d.wall_forces_and_sum - d0.wall_forces_and_sum,
                d.integration - d0.integration, d.insertion - d0.insertion, d.outlets - d0.outlets,
                c.particle_void_fraction - c0.particle_void_fraction, c.fluid_force - c0.fluid_force,
                c.cells - c0.cells, s.diagnostics, s.download, s.encode, s.send, s.output},
               {s.busy_start, s.busy_end});
  start_step_clock();
}

void DemServer::write_timing_summary() {
  if (!timing_) return;
  const std::string json = (std::filesystem::path(dir_) / "dem_timing.json").string();
  timing_->write_summary(json, {{"particles", double(sys_.particles().size())},
                                {"cells", double(cells_)},
                                {"dem_substeps", double(coupling_->substeps())},
                                {"peak_resident_bytes", double(peak_resident_bytes())}});
  std::fprintf(log_, "timing report: %s (per CFD step: dem_timing.csv)\n", json.c_str());
}

bool DemServer::end_time_reached() const { return sys_.time() >= end_time_ - 0.5 * fluid_dt_; }

void DemServer::write_checkpoint_now() {
  if (sys_.step_count() == checkpoint_step_) return;
  checkpoint_step_ = sys_.step_count();
  DemStateView state = sys_.state_view();
  coupling_->add_to(state);
  write_checkpoint(checkpoint_, state, log_);
}

void DemServer::write_frame() {
  if (sys_.step_count() == frame_step_) return;
  frame_step_ = sys_.step_count();
  frames_->write(sys_);
}

// After each reply: frames and checkpoints at their intervals (the CFD side
// is computing meanwhile), and the progress line.
void DemServer::write_output(bool force) {
  const double dt = fluid_dt_;
  if (force || sys_.time() >= next_frame_ - 0.5 * dt) {
    write_frame();
    next_frame_ = next_multiple(case_.output.interval, sys_.time(), dt);
  }
  if (force || sys_.time() >= next_checkpoint_ - 0.5 * dt) {
    write_checkpoint_now();
    next_checkpoint_ = next_multiple(case_.output.checkpoint_interval, sys_.time(), dt);
  }
  if (outlet_log_ && sys_.time() >= next_outlet_row_ - 0.5 * dt) {
    outlet_log_->row(sys_.time(), sys_.outlet_totals());
    next_outlet_row_ = next_multiple(case_.output.outlet_row_interval(), sys_.time(), dt);
  }
  if (wall_load_log_ && sys_.time() >= next_wall_load_row_ - 0.5 * dt) {
    wall_load_log_->row(sys_.time(), sys_.wall_impulse());
    next_wall_load_row_ = next_multiple(case_.output.wall_load_interval, sys_.time(), dt);
  }
  if (progress_->due())
    progress_->update(sys_.time(), sys_.step_count(),
                      fmt::format("CFD step {} | {} particles | {} sub-steps", last_step_, sys_.particles().size(),
                                  coupling_->substeps()));
}

int DemServer::run() {
  if (sys_.step_count() == 0)
    for (const std::string& line : placement_warnings_) std::fprintf(log_, "%s\n", line.c_str());
  open_listener();
  progress_ = std::make_unique<Progress>(options_.progress_end_time > 0.0 ? options_.progress_end_time : end_time_,
                                         case_.output.progress_interval, log_, sys_.time(), sys_.step_count());
  start_step_ = sys_.step_count();
  try {
    accept_parts();
    winnow_listener_close(&listener_);
    listening_ = false;
    std::vector<ReceivedMessage> first = receive_all("MESH");
    if (first.front().header.type != WINNOW_MSG_MESH)
      throw LinkError(WINNOW_ERR_PROTOCOL, fmt::format("expected MESH after WELCOME, got {}",
                                                       winnow_message_name(first.front().header.type)));
    receive_mesh(first);
    if (sys_.step_count() == 0) write_frame();
    timing_ = std::make_unique<TimingReport>((std::filesystem::path(dir_) / "dem_timing.csv").string(),
                                             kServerTimingParts, std::vector<std::string>{"busy_start", "busy_end"});
    start_step_clock();
    next_frame_ = next_multiple(case_.output.interval, sys_.time(), fluid_dt_);
    next_checkpoint_ = next_multiple(case_.output.checkpoint_interval, sys_.time(), fluid_dt_);
    next_outlet_row_ = next_multiple(case_.output.outlet_row_interval(), sys_.time(), fluid_dt_);
    next_wall_load_row_ = next_multiple(case_.output.wall_load_interval, sys_.time(), fluid_dt_);
    for (;;) {
      const std::int64_t step = last_step_ + 1;
      std::vector<ReceivedMessage> m = receive_all(fmt::format("FIELDS of step {}", step));
      const std::uint16_t type = m.front().header.type;
      if (type == WINNOW_MSG_FIELDS && end_time_reached()) {
        send_all_empty(WINNOW_MSG_END, last_step_, "END (the DEM's end time)");
        std::fprintf(log_, "\nthe DEM reached its end time %.6g s; told the client to stop\n", end_time_);
        break;
      }
      if (type == WINNOW_MSG_FIELDS) {
        handle_fields(step, m);
        timed(true, times_.output, [&] { write_output(false); });
        record_step(step);
      } else if (type == WINNOW_MSG_MESH) {
        receive_mesh(m);
      } else if (type == WINNOW_MSG_OUTPUT) {
        timed(true, times_.output, [&] { write_output(true); });
      } else if (type == WINNOW_MSG_END) {
        send_all_empty(WINNOW_MSG_END, last_step_, "END");
        break;
      } else {
        throw LinkError(WINNOW_ERR_PROTOCOL, fmt::format("expected FIELDS of step {} (or MESH, OUTPUT, END), got {}",
                                                         step, winnow_message_name(type)));
      }
    }
  } catch (const LinkError& e) {
    std::fflush(log_);
    std::fprintf(stderr, "\nwinnow dem serve: error: %s\n", e.what());
    for (Part& p : parts_) p.link.send_error(e.code(), e.what());
    if (e.code() == WINNOW_ERR_SERVER) {
      std::fprintf(stderr, "winnow dem serve: no checkpoint written of a state that is not finite; the last one "
                           "written, if any, is in %s\n",
                   checkpoint_.c_str());
    } else if (sys_.step_count() != start_step_) {
      write_checkpoint_now();
      std::fprintf(stderr, "winnow dem serve: the DEM state at t = %.9g s (step %ld) is in %s\n", sys_.time(),
                   sys_.step_count(), checkpoint_.c_str());
    } else {
      // Nothing ran: the state is the one the server started from. A
      // checkpoint written now would lack the fluid forces a restart
      // checkpoint holds (no fields have arrived), so the one there stays.
      std::fprintf(stderr, "winnow dem serve: no step was served; no checkpoint written (%s left as it was)\n",
                   checkpoint_.c_str());
    }
    write_timing_summary();
    return kServeLinkFailed;
  } catch (const UnstableStateError& e) {
    // The DEM went non-finite: the client learns why, with the likely cause,
    // instead of finding the connection closed. No checkpoint of such a
    // state: the last one written stays.
    const UnstableStateError told(fmt::format("{}: {}; no checkpoint of this state was written (the last one, if "
                                              "any, is {})",
                                              e.what(), instability_advice(case_, motion_, fastest_gas_), checkpoint_));
    for (Part& p : parts_) p.link.send_error(WINNOW_ERR_SERVER, told.what());
    write_timing_summary();
    throw told;
  } catch (const std::exception& e) {
    // Another failure of the DEM itself: the client learns why. No
    // checkpoint; the caller reports the error.
    for (Part& p : parts_) p.link.send_error(WINNOW_ERR_SERVER, e.what());
    write_timing_summary();
    throw;
  }
  write_frame();
  if (outlet_log_) outlet_log_->row(sys_.time(), sys_.outlet_totals());
  if (wall_load_log_) wall_load_log_->row(sys_.time(), sys_.wall_impulse());
  write_checkpoint_now();
  progress_->finish(sys_.time(), sys_.step_count(), fmt::format("CFD step {}", last_step_));
  write_timing_summary();
  std::fprintf(log_, "done: %ld DEM steps, %ld CFD steps, %d frames; checkpoint %s; peak memory %s (device arrays at "
                     "most %s)\n",
               sys_.step_count(), last_step_, frames_->frames(), checkpoint_.c_str(),
               format_bytes(double(peak_resident_bytes())).c_str(),
               format_bytes(double(device_memory_use().peak_bytes)).c_str());
  if (copied_steps_ > 0)
    std::fprintf(log_, "device copies per CFD step (fields in, sub-steps, results out; output not counted): %.4g "
                       "bytes up, %.4g bytes down, %.3g copies\n",
                 double(step_copies_.to_device_bytes) / double(copied_steps_),
                 double(step_copies_.to_host_bytes) / double(copied_steps_),
                 double(step_copies_.crossed_calls()) / double(copied_steps_));
  return kServeDone;
}

}  // namespace

std::string server_token() {
  char buf[WINNOW_TOKEN_BUFFER];
  std::uint32_t length = 0;
  winnow_wire_error err{};
  if (winnow_token_from_environment(buf, &length, &err) != WINNOW_OK) throw std::runtime_error(err.text);
  return std::string(buf, length);
}

int serve_dem_case(DemCase c, const ServeOptions& options, std::FILE* log) {
  DemServer server(c, options, log);
  return server.run();
}

}  // namespace winnow
