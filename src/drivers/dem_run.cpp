#include "drivers/dem_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <fmt/format.h>
#include <stdexcept>
#include <vector>

#include "core/device_memory.hpp"
#include "core/memory_usage.hpp"
#include "dem/unstable_state.hpp"
#include "formats/checkpoint.hpp"
#include "formats/frame_writer.hpp"
#include "formats/instability_advice.hpp"
#include "formats/outlet_log.hpp"
#include "formats/wall_load_log.hpp"
#include "formats/placement_check.hpp"
#include "formats/progress.hpp"
#include "formats/vtk_writer.hpp"

namespace winnow {

namespace {

// The run's advice (formats/instability_advice.hpp) is added where the error is
// caught, in run_dem_case.
void check_finite(const Diagnostics& d, const DemSystem& sys) {
  if (std::isfinite(d.kinetic_energy)) return;
  throw UnstableStateError(fmt::format("the simulation became unstable at t = {:.6g} s (step {}): the kinetic energy "
                                       "is not finite",
                                       sys.time(), sys.step_count()));
}

// Spheres created inside each other (or a wall) would be shot apart on the
// first step; coincident centres have no contact normal at all.
void check_initial_overlap(DemSystem& sys, std::FILE* log) {
  const Diagnostics d = sys.diagnostics();
  if (!std::isfinite(d.max_overlap_ratio) || d.max_overlap_ratio >= 0.5)
    throw std::runtime_error(fmt::format(
        "particles start overlapping by {:.0f}% of a diameter (a sphere inside another or inside a wall): check "
        "the [[particles]] positions, the [[lattice]] spacing and origin, and the walls",
        100.0 * d.max_overlap_ratio));
  if (d.max_overlap_ratio > 0.01)
    std::fprintf(log, "warning: particles start overlapping by up to %.1f%% of a diameter; they will be pushed apart\n",
                 100.0 * d.max_overlap_ratio);
}

// A feed whose region is too full to place its spheres falls behind; say so
// once per insertion, since the run then does not do what the case asks.
void warn_about_backlog(const DemSystem& sys, std::vector<bool>& warned, std::FILE* log) {
  const std::vector<Inserter>& ins = sys.inserters();
  for (std::size_t k = 0; k < ins.size(); ++k) {
    const long behind = ins[k].target(sys.time()) - ins[k].inserted();
    if (warned[k] || behind <= std::max(10L, ins[k].target(sys.time()) / 100)) continue;
    std::fprintf(log,
                 "\nwarning: [[insertion]] #%zu is %ld spheres behind at t = %.4g s: its region is too full to place "
                 "them without overlaps; make the region larger or the rate lower\n",
                 k + 1, behind, sys.time());
    warned[k] = true;
  }
}

std::string status(const Diagnostics& d) {
  return fmt::format("KE {:.3e} J | max overlap {:.2f}% d | contacts {}", d.kinetic_energy,
                     100.0 * d.max_overlap_ratio, d.particle_contacts + d.wall_contacts);
}

void print_header(const DemCase& c, DemSystem& sys, long total, double end_time, const std::string& dir,
                  std::FILE* log) {
  const double dt = c.settings.time_step;
  std::fprintf(log,
               "winnow dem: case '%s' | %zu particles, %zu walls, %zu materials, %zu insertions, %zu outlets | "
               "dt = %.4g s (%.1f%% of Rayleigh time %.4g s) | %ld steps to t = %.4g s | backend %s x%d\n",
               c.name.c_str(), sys.particles().size(), c.walls.size(), c.materials.size(),
               c.settings.insertions.size(), c.settings.outlets.size(), dt, 100.0 * dt / c.rayleigh_time,
               c.rayleigh_time, total, end_time, backend_name(), backend_parallelism());
  std::fprintf(log, "output: %s/particles.pvd (open in ParaView)\n", dir.c_str());
}

RunSummary summarize(DemSystem& sys, const FrameWriter& frames, const Progress& progress, const Diagnostics& d,
                     const std::string& dir) {
  RunSummary r;
  r.steps = sys.step_count();
  r.sim_time = sys.time();
  r.wall_seconds = progress.elapsed();
  r.frames = frames.frames();
  r.rebuilds = sys.neighbors().rebuild_count();
  r.final_state = d;
  r.output_directory = dir;
  return r;
}

// The last checkpoint a run wrote (time < 0: none yet), for the message of
// a run that goes unstable after it.
struct LastCheckpoint {
  double time = -1.0;
  std::string path;
};

RunSummary run_steps(DemCase& c, const RunOptions& options, std::FILE* log, LastCheckpoint& saved) {
  const double end_time = options.end_time > 0.0 ? options.end_time : c.end_time;
  const std::string dir = options.output_directory.empty() ? c.output.directory : options.output_directory;
  // The case's spheres go to the system (released once on the device);
  // what the placement check says of them is kept for the log.
  const std::vector<std::string> warnings = options.restart_file.empty() ? placement_warnings(c)
                                                                         : std::vector<std::string>{};
  DemSystem sys(std::move(c.particles), c.walls, c.materials, c.overrides, c.settings);
  const double dt = sys.time_step();
  const long total = long(std::ceil(end_time / dt - 1e-9));
  print_header(c, sys, total, end_time, dir, log);
  if (!options.restart_file.empty()) {
    try {
      sys.restore(read_checkpoint(options.restart_file));
    } catch (const std::invalid_argument& e) {
      throw CheckpointError(fmt::format("cannot restart from {}: {}", options.restart_file, e.what()));
    }
    std::fprintf(log, "restarted from %s at t = %.6g s (step %ld)\n", options.restart_file.c_str(), sys.time(),
                 sys.step_count());
  } else {
    check_initial_overlap(sys, log);
    for (const std::string& line : warnings) std::fprintf(log, "%s\n", line.c_str());
  }
  const std::string checkpoint = (std::filesystem::path(dir) / "checkpoint.wnc").string();
  const long first_step = sys.step_count();
  FrameWriter frames(dir, sys.time());
  if (sys.step_count() == 0) frames.write(sys);
  Progress progress(end_time, c.output.progress_interval, log, sys.time(), sys.step_count());
  double next_frame = next_multiple(c.output.interval, sys.time(), dt);
  double next_checkpoint = next_multiple(c.output.checkpoint_interval, sys.time(), dt);
  const double outlet_interval = c.output.outlet_row_interval();
  double next_outlet_row = next_multiple(outlet_interval, sys.time(), dt);
  std::unique_ptr<OutletLog> outlet_log;
  if (!c.outlet_names.empty())
    outlet_log = std::make_unique<OutletLog>((std::filesystem::path(dir) / "outlets.csv").string(), c.outlet_names,
                                             sys.outlet_totals(), sys.time());
  const double wall_load_interval = c.output.wall_load_interval;
  double next_wall_load_row = next_multiple(wall_load_interval, sys.time(), dt);
  std::unique_ptr<WallLoadLog> wall_load_log;
  if (wall_load_interval > 0.0) {
    sys.keep_wall_load(true);
    wall_load_log = std::make_unique<WallLoadLog>((std::filesystem::path(dir) / "wall_load.csv").string(),
                                                  sys.wall_impulse(), sys.time());
  }
  Diagnostics d;
  std::vector<bool> warned(sys.inserters().size(), false);
  TransferCounters in_steps;  // host<->device copies made by the steps themselves
  for (long s = sys.step_count() + 1; s <= total; ++s) {
    const TransferCounters before = transfer_counters();
    sys.step();
    in_steps = in_steps + (transfer_counters() - before);
    const bool last = s == total;
    if (c.output.interval > 0.0 && sys.time() >= next_frame - 0.5 * dt && !last) {
      frames.write(sys);
      next_frame = next_multiple(c.output.interval, sys.time(), dt);
    }
    if (outlet_log && sys.time() >= next_outlet_row - 0.5 * dt && !last) {
      outlet_log->row(sys.time(), sys.outlet_totals());
      next_outlet_row = next_multiple(outlet_interval, sys.time(), dt);
    }
    if (wall_load_log && sys.time() >= next_wall_load_row - 0.5 * dt && !last) {
      wall_load_log->row(sys.time(), sys.wall_impulse());
      next_wall_load_row = next_multiple(wall_load_interval, sys.time(), dt);
    }
    if (c.output.checkpoint_interval > 0.0 && sys.time() >= next_checkpoint - 0.5 * dt && !last) {
      check_finite(sys.diagnostics(), sys);  // never a checkpoint of a non-finite state over a good one
      write_checkpoint(checkpoint, sys.state_view(), log);
      saved = {sys.time(), checkpoint};
      next_checkpoint = next_multiple(c.output.checkpoint_interval, sys.time(), dt);
    }
    if (s % 32 == 0 && !last && progress.due()) {
      d = sys.diagnostics();
      check_finite(d, sys);
      warn_about_backlog(sys, warned, log);
      progress.update(sys.time(), sys.step_count(), status(d), true);
    }
  }
  frames.write(sys);
  if (outlet_log) outlet_log->row(sys.time(), sys.outlet_totals());
  if (wall_load_log) wall_load_log->row(sys.time(), sys.wall_impulse());
  d = sys.diagnostics();
  check_finite(d, sys);
  write_checkpoint(checkpoint, sys.state_view(), log);
  progress.finish(sys.time(), sys.step_count(), status(d));
  RunSummary r = summarize(sys, frames, progress, d, dir);
  r.step_copies = in_steps;
  const double run_steps = std::max(1.0, double(total - first_step));
  std::fprintf(log,
               "done: %ld steps in %s, %d frames, %ld neighbour-list builds; checkpoint %s; peak memory %s (device "
               "arrays at most %s)\n",
               r.steps, format_duration(r.wall_seconds).c_str(), r.frames, r.rebuilds, checkpoint.c_str(),
               format_bytes(double(peak_resident_bytes())).c_str(),
               format_bytes(double(device_memory_use().peak_bytes)).c_str());
  std::fprintf(log, "device copies in the steps: %.4g bytes up, %.4g bytes down, %.3g copies per step (frames and "
                    "checkpoints not counted)\n",
               double(in_steps.to_device_bytes) / run_steps, double(in_steps.to_host_bytes) / run_steps,
               double(in_steps.crossed_calls()) / run_steps);
  return r;
}

}  // namespace

RunSummary run_dem_case(DemCase c, const RunOptions& options, std::FILE* log) {
  LastCheckpoint saved;
  const CaseMotion motion = case_motion(c);  // before run_steps releases the spheres
  try {
    return run_steps(c, options, log, saved);
  } catch (const UnstableStateError& e) {
    const std::string last = saved.time >= 0.0 ? fmt::format("; the last checkpoint, at t = {:.6g} s, is {}",
                                                             saved.time, saved.path)
                                               : "; no checkpoint of this run was written";
    throw UnstableStateError(fmt::format("{}: {}{}", e.what(), instability_advice(c, motion), last));
  }
}

}  // namespace winnow
