// Coupling benchmark (issue 4): what the coupling kernels cost per particle
// per DEM step beside the contact kernels, on the benchmark bed of
// dem_bed (bench/liggghts/bed.in: 102,400 spheres of 4 mm in a
// 384 x 384 x 192 mm box) under a 3-d fluid mesh of cubic cells over the
// box, handed over as an unstructured list.
//
// Phases, on the same settled bed: S uncoupled DEM steps (contacts, walls,
// integration: the DEM's own cost), then C CFD steps of `--substeps` DEM
// sub-steps each against a frozen uniform upward gas flow (air at
// `--gas-velocity`, below minimum fluidization so the bed stays a bed), with
// the coupling's own timers on. Prints one JSON line.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "benchmark_bed.hpp"
#include "core/device_memory.hpp"
#include "coupling/fluid_coupling.hpp"
#include "dem/dem_system.hpp"

using namespace winnow;

namespace {

constexpr double kBoxSide = 0.384;

DemSystem make_bed_system(const bench::LiggghtsBed& bed, double dt) {
  DemSettings s;
  s.time_step = dt;
  s.skin = 0.001;
  s.gravity = {0, 0, -9.81};
  s.contact.rolling = RollingModel::constant_torque;
  return DemSystem(bed.particles, bed.walls, bed.materials, {}, s);
}

FluidMesh box_mesh(double cell, double height) {
  FluidMesh mesh;
  const int nx = int(std::lround(kBoxSide / cell)), nz = int(std::lround(height / cell));
  const double hx = kBoxSide / nx, hz = height / nz;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i) {
        mesh.centres.push_back({(i + 0.5) * hx, (j + 0.5) * hx, (k + 0.5) * hz});
        mesh.volumes.push_back(hx * hx * hz);
      }
  return mesh;
}

FluidState upward_air(std::size_t cells, double velocity) {
  FluidState f;
  f.velocity.assign(cells, Vec3{0, 0, velocity});
  Mat3 zero;
  for (double& g : zero.m) g = 0.0;
  f.velocity_gradient.assign(cells, zero);
  f.pressure_gradient.assign(cells, Vec3{0, 0, -1.2 * 9.81});  // hydrostatic air
  f.density = 1.2;
  f.viscosity = 1.8e-5;
  return f;
}


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Winnow coupling benchmark (prints one JSON line)"};
  long particles = 102400, steps = 200, settle = 10000, cfd_steps = 10;
  int substeps = 20;
  double dt = 6e-5, cell = 0.012, gas_velocity = 0.5;
  std::string mode = "particle_shares", drag_eps = "cell";
  app.add_option("--particles", particles, "Number of spheres (80 x 80 lattice layers)")->check(CLI::PositiveNumber);
  app.add_option("--settle", settle, "Settling steps before timing")->check(CLI::NonNegativeNumber);
  app.add_option("--steps", steps, "Timed uncoupled DEM steps")->check(CLI::PositiveNumber);
  app.add_option("--cfd-steps", cfd_steps, "Timed CFD steps")->check(CLI::PositiveNumber);
  app.add_option("--substeps", substeps, "DEM sub-steps per CFD step")->check(CLI::PositiveNumber);
  app.add_option("--dt", dt, "DEM time step (s)")->check(CLI::PositiveNumber);
  app.add_option("--cell", cell, "Fluid cell side (m)")->check(CLI::PositiveNumber);
  app.add_option("--gas-velocity", gas_velocity, "Interstitial air velocity, upward (m/s)");
  app.add_option("--cell-mode", mode, "particle_shares or sampling_sphere");
  app.add_option("--drag-void-fraction", drag_eps, "cell or particle");
  CLI11_PARSE(app, argc, argv);
  CouplingSettings cs;
  if (!parse_cell_coupling_mode(mode.c_str(), cs.cell_mode) ||
      !parse_drag_void_fraction(drag_eps.c_str(), cs.drag_void_fraction)) {
    std::fprintf(stderr, "coupling: unknown --cell-mode or --drag-void-fraction\n");
    return 2;
  }

  const bench::LiggghtsBed bed = bench::liggghts_bed(particles);
  DemSystem sys = make_bed_system(bed, dt);
  auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < settle; ++k) {
    sys.step();
    if ((k + 1) % 1000 == 0) std::fprintf(stderr, "settling: step %ld / %ld, %.1f s\n", k + 1, settle, bench::seconds_since(t0));
  }
  device_synchronize("settle");

  t0 = std::chrono::steady_clock::now();
  sys.run(steps);
  device_synchronize("uncoupled steps");
  const double dem_seconds = bench::seconds_since(t0);

  const FluidMesh mesh = box_mesh(cell, bed.height);
  FluidCoupling coupling(sys, cs);
  coupling.enable_timing(true);
  coupling.set_mesh(mesh, substeps * dt * (1.0 - 1e-9));
  const FluidState air = upward_air(mesh.size(), gas_velocity);
  coupling.set_fluid(air);
  const CouplingTimings before = coupling.timings();
  const long steps_before = sys.step_count();
  // Each CFD step as the server runs it: the fields in, the sub-steps, the
  // cell results out (the copies the protocol's arrays cost on a GPU).
  const TransferCounters copies_before = transfer_counters();
  t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < cfd_steps; ++k) {
    if (k > 0) coupling.set_fluid(air);
    coupling.advance();
    (void)coupling.cell_results().download();
  }
  device_synchronize("coupled steps");
  const double coupled_seconds = bench::seconds_since(t0);
  const TransferCounters copies = transfer_counters() - copies_before;
  const long coupled_steps = sys.step_count() - steps_before;
  const CouplingTimings& t = coupling.timings();

  const double n = double(sys.particles().size());
  const double per = 1e9 / (n * double(coupled_steps));  // ns per particle per DEM step
  const double dem_ns = 1e9 * dem_seconds / (n * double(steps));
  const double force_ns = (t.fluid_force - before.fluid_force) * per;
  const double eps_ns = (t.particle_void_fraction - before.particle_void_fraction) * per;
  const double cells_ns = (t.cells - before.cells) * per;
  const double coupled_ns = coupled_seconds * per;
  std::printf(
      "{\"benchmark\":\"coupling\",\"particles\":%ld,\"cells\":%zu,\"cell_side\":%.4g,\"cell_mode\":\"%s\","
      "\"drag_void_fraction\":\"%s\",\"substeps\":%d,\"cfd_steps\":%ld,"
      "\"dem_step_ns_per_particle\":%.4g,\"coupled_step_ns_per_particle\":%.4g,"
      "\"fluid_force_ns_per_particle_step\":%.4g,\"particle_void_fraction_ns_per_particle_step\":%.4g,"
      "\"cell_pass_ns_per_particle_step\":%.4g,\"cell_pass_ns_per_particle_per_cfd_step\":%.4g,"
      "\"coupling_over_dem\":%.4g,\"bytes_to_device_per_cfd_step\":%.6g,\"bytes_to_host_per_cfd_step\":%.6g,"
      "\"copies_per_cfd_step\":%.4g,\"backend\":\"%s\",\"threads\":%d}\n",
      long(n), mesh.size(), cell, cell_coupling_mode_name(cs.cell_mode), drag_void_fraction_name(cs.drag_void_fraction),
      coupling.substeps(), cfd_steps, dem_ns, coupled_ns, force_ns, eps_ns, cells_ns, cells_ns * coupling.substeps(),
      (force_ns + eps_ns + cells_ns) / dem_ns, double(copies.to_device_bytes) / double(cfd_steps),
      double(copies.to_host_bytes) / double(cfd_steps), double(copies.crossed_calls()) / double(cfd_steps),
      backend_name(), backend_parallelism());
  return 0;
}
