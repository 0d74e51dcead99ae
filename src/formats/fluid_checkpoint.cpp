#include "formats/fluid_checkpoint.hpp"

#include <cstdint>

#include "formats/atomic_file.hpp"

namespace winnow {

namespace {

constexpr SectionFileKind kFluidCheckpoint{"WINNOWCF", fluid_checkpoint_format_version, "Winnow fluid checkpoint"};

// The per-face sections of velocity component d: "f.u0", "f.flux2", ...
std::string face_tag(const char* stem, int d) { return std::string("f.") + stem + char('0' + d); }

}  // namespace

void write_fluid_checkpoint(const std::string& path, const FluidCheckpoint& c) {
  const cfd::FlowState& s = c.flow;
  SectionWriter w(kFluidCheckpoint);
  w.section("meta.f64", std::vector<double>{s.time, s.time_step, s.last_step, s.gas_volume_rate});
  w.section("meta.i64", std::vector<std::int64_t>{c.step, c.cells[0], c.cells[1], c.cells[2], s.has_history,
                                                  s.void_fraction_set});
  w.section("c.eps", s.eps);
  w.section("c.eps_old", s.eps_old);
  w.section("c.eps_old2", s.eps_old2);
  w.section("c.pressure", s.pressure);
  w.section("c.beta", s.beta);
  w.section("c.source", s.source);
  w.section("c.u_star", s.u_star);
  for (int d = 0; d < 3; ++d) {
    w.section(face_tag("u", d), s.u[d]);
    w.section(face_tag("flux", d), s.flux[d]);
    w.section(face_tag("u_old2_", d), s.u_old2[d]);
    w.section(face_tag("flux_old2_", d), s.flux_old2[d]);
  }
  AtomicFile f(path);
  w.write_to(f);
  f.commit(Durability::synced);
}

FluidCheckpoint read_fluid_checkpoint(const std::string& path) {
  SectionReader r(kFluidCheckpoint, path);
  r.parse();
  FluidCheckpoint c;
  cfd::FlowState& s = c.flow;
  const std::vector<double> mf = r.get_exactly<double>("meta.f64", 4);
  const std::vector<std::int64_t> mi = r.get_exactly<std::int64_t>("meta.i64", 6);
  s.time = mf[0];
  s.time_step = mf[1];
  s.last_step = mf[2];
  s.gas_volume_rate = mf[3];
  c.step = long(mi[0]);
  for (int d = 0; d < 3; ++d) {
    if (mi[1 + d] < 1 || mi[1 + d] > (std::int64_t(1) << 30)) r.fail("the grid's cell counts are out of range");
    c.cells[d] = int(mi[1 + d]);
  }
  s.has_history = mi[4] != 0;
  s.void_fraction_set = mi[5] != 0;
  const std::size_t n = std::size_t(c.cells[0]) * std::size_t(c.cells[1]) * std::size_t(c.cells[2]);
  s.eps = r.get_exactly<double>("c.eps", n);
  s.eps_old = r.get_exactly<double>("c.eps_old", n);
  s.eps_old2 = r.get_exactly<double>("c.eps_old2", n);
  s.pressure = r.get_exactly<double>("c.pressure", n);
  s.beta = r.get_exactly<double>("c.beta", n);
  s.source = r.get_exactly<Vec3>("c.source", n);
  s.u_star = r.get_exactly<Vec3>("c.u_star", n);
  // Face counts depend on the boundaries (a periodic axis has n_d faces,
  // else n_d + 1): FlowSolver::restore checks them against its grid.
  for (int d = 0; d < 3; ++d) {
    s.u[d] = r.get<double>(face_tag("u", d).c_str());
    s.flux[d] = r.get<double>(face_tag("flux", d).c_str());
    s.u_old2[d] = r.get<double>(face_tag("u_old2_", d).c_str());
    s.flux_old2[d] = r.get<double>(face_tag("flux_old2_", d).c_str());
  }
  if (!(s.time >= 0.0) || !(s.time_step > 0.0) || c.step < 0) r.fail("the time, time step or step is out of range");
  return c;
}

}  // namespace winnow
