#include "formats/shared_tables.hpp"

#include <filesystem>

namespace winnow {

SimulationTable read_simulation_table(TableReader& top) {
  const toml::table* t = top.table("simulation");
  if (!t) top.fail_here("the [simulation] table is required (it holds end_time)");
  TableReader r(*t, top.file(), "[simulation]");
  SimulationTable s;
  s.end_time = r.number("end_time", std::nullopt, positive());
  s.time_step = r.number("time_step", 0.0, non_negative());
  s.rayleigh_fraction = r.number("rayleigh_fraction", default_rayleigh_fraction, in_range(1e-6, 1.0));
  s.gravity = r.vec3("gravity", Vec3{0.0, 0.0, -9.81});
  r.finish();
  return s;
}

OutputSettings read_output_table(TableReader& top, const std::string& file) {
  const std::filesystem::path case_dir = std::filesystem::path(file).parent_path();
  OutputSettings o;
  o.directory = (case_dir / "results").string();
  const toml::table* t = top.table("output");
  if (!t) return o;
  TableReader r(*t, file, "[output]");
  const std::string dir = r.string("directory", std::string("results"));
  o.directory = std::filesystem::path(dir).is_absolute() ? dir : (case_dir / dir).string();
  o.interval = r.number("interval", 0.0, non_negative());
  o.progress_interval = r.number("progress_interval", 2.0, positive());
  o.checkpoint_interval = r.number("checkpoint_interval", 0.0, non_negative());
  o.outlet_interval = r.number("outlet_interval", 0.0, non_negative());
  o.wall_load_interval = r.number("wall_load_interval", 0.0, non_negative());
  r.finish();
  return o;
}

}  // namespace winnow
