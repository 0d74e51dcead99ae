#include "drivers/coupled_timing.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <stdexcept>

#include "formats/timing_report.hpp"

namespace winnow {

namespace {

using Row = std::map<std::string, double>;

double column(const Row& r, const std::string& name, const std::string& file) {
  const auto it = r.find(name);
  if (it == r.end()) throw std::runtime_error(fmt::format("the timing report {} has no column '{}'", file, name));
  return it->second;
}

// The server's parts that run inside the client's wait for RESULTS: from
// decoding FIELDS to encoding RESULTS (its reading and sending overlap the
// client's own).
const std::vector<std::string> kServerInsideWait = {
    "exchange.decode",   "exchange.upload",   "dem.neighbour_list", "dem.pair_forces",
    "dem.wall_forces_and_sum", "dem.integration", "dem.insertion", "dem.outlets",
    "dem.diagnostics",   "coupling.particle_void_fraction", "coupling.fluid_force", "coupling.cells",
    "exchange.download", "exchange.encode"};

}  // namespace

const std::vector<std::string>& coupled_timing_parts() {
  static const std::vector<std::string> parts = {
      "cfd.solve",       "dem.neighbour_list", "dem.pair_forces", "dem.wall_forces_and_sum",
      "dem.integration", "dem.insertion",      "dem.outlets",     "dem.diagnostics",
      "coupling.particle_void_fraction",       "coupling.fluid_force", "coupling.cells",
      "exchange.client_serialisation",         "exchange.socket", "exchange.server_serialisation",
      "exchange.waiting", "output"};
  return parts;
}

long merge_coupled_timing(const std::string& client_csv, const std::string& server_csv, const std::string& out_csv,
                          const std::string& out_json, const std::map<std::string, double>& facts) {
  const auto client = read_timing_csv(client_csv);
  const auto server = read_timing_csv(server_csv);
  TimingReport merged(out_csv, coupled_timing_parts());
  for (const auto& [step, row] : client) {
    const auto it = server.find(step);
    if (it == server.end()) continue;
    const Row& c = row;  // a named reference: C++17 lambdas cannot capture a structured binding (clang)
    const Row& s = it->second;
    const auto cc = [&](const char* n) { return column(c, n, client_csv); };
    const auto sc = [&](const std::string& n) { return column(s, n, server_csv); };
    double inside_wait = 0.0;
    for (const std::string& n : kServerInsideWait) inside_wait += sc(n);
    // Under load the client's send may return after the server has begun
    // its work (a preempted client): that stretch of the send was the
    // server's, and is moved from the socket to the server's parts.
    const double overlap = std::max(0.0, std::min(sc("at.busy_end"), cc("at.send_end")) -
                                             std::max(sc("at.busy_start"), cc("at.send_start")));
    const double server_serialisation =
        sc("exchange.decode") + sc("exchange.upload") + sc("exchange.download") + sc("exchange.encode");
    merged.row(step, cc("total"),
               {cc("cfd.solve"), sc("dem.neighbour_list"), sc("dem.pair_forces"), sc("dem.wall_forces_and_sum"),
                sc("dem.integration"), sc("dem.insertion"), sc("dem.outlets"), sc("dem.diagnostics"),
                sc("coupling.particle_void_fraction"), sc("coupling.fluid_force"), sc("coupling.cells"),
                cc("exchange.prepare") + cc("exchange.encode") + cc("exchange.decode") + cc("exchange.apply"),
                cc("exchange.send") - overlap + cc("exchange.receive"), server_serialisation,
                cc("exchange.wait") + overlap - inside_wait, cc("output")});
  }
  merged.write_summary(out_json, facts);
  return merged.rows();
}

}  // namespace winnow
