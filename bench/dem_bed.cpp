// DEM benchmark: the settled bed of bench/liggghts/bed.in.
// 102,400 spheres (d 4 mm, rho 2700, E 1e7 Pa, nu 0.3, e 0.9, mu 0.3,
// constant-torque rolling friction 0.01) created on an 80 x 80 x 16 simple
// cubic lattice (4.8 mm, +-0.3 mm jitter) in a 384 x 384 x 192 mm box of six
// plane walls, dt = 6e-5 s, gravity. Settles for --settle steps, then times
// --steps steps and prints one JSON line.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/device_memory.hpp"
#include "benchmark_bed.hpp"
#include "dem_parts_json.hpp"
#include "dem/dem_system.hpp"

using namespace winnow;

int main(int argc, char** argv) {
  CLI::App app{"Winnow DEM bed benchmark (prints one JSON line)"};
  long particles = 102400, steps = 1000, settle = 10000;
  double dt = 6e-5, skin = 0.001;
  bool breakdown = false;
  app.add_option("--particles", particles, "Number of spheres (80 x 80 lattice layers)")->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "Timed steps")->check(CLI::PositiveNumber);
  app.add_option("--settle", settle, "Settling steps before timing")->check(CLI::NonNegativeNumber);
  app.add_option("--dt", dt, "Time step (s)")->check(CLI::PositiveNumber);
  app.add_option("--skin", skin, "Neighbour skin (m)")->check(CLI::PositiveNumber);
  app.add_flag("--breakdown", breakdown,
               "Also time each part of the timed steps (DemTimings; one clock read per part and step) and print "
               "them as \"parts\"");
  CLI11_PARSE(app, argc, argv);

  const bench::LiggghtsBed bed = bench::liggghts_bed(particles);
  DemSettings s;
  s.time_step = dt;
  s.skin = skin;
  s.gravity = {0, 0, -9.81};
  s.contact.rolling = RollingModel::constant_torque;
  DemSystem sys(bed.particles, bed.walls, bed.materials, {}, s);

  auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < settle; ++k) {
    sys.step();
    if ((k + 1) % 1000 == 0)
      std::fprintf(stderr, "settling: step %ld / %ld, %.1f s\n", k + 1, settle, bench::seconds_since(t0));
  }
  device_synchronize("settle");
  const double settle_seconds = bench::seconds_since(t0);
  const long rebuilds_before = sys.neighbors().rebuild_count();

  sys.enable_timing(breakdown);
  const TransferCounters copies_before = transfer_counters();
  t0 = std::chrono::steady_clock::now();
  sys.run(steps);
  device_synchronize("timed steps");
  const double seconds = bench::seconds_since(t0);
  const TransferCounters copies = transfer_counters() - copies_before;

  const Diagnostics d = sys.diagnostics();
  const double n = double(sys.particles().size());
  std::printf(
      "{\"benchmark\":\"dem_bed\",\"particles\":%ld,\"steps\":%ld,\"seconds\":%.6g,\"particle_steps_per_second\":%.6g,"
      "\"neighbor_list_rebuilds\":%ld,\"contacts_per_particle\":%.4g,\"neighbor_pairs_per_particle\":%.4g,"
      "\"kinetic_energy\":%.6g,\"max_overlap_ratio\":%.4g,\"settle_steps\":%ld,\"settle_seconds\":%.6g,"
      "\"bytes_to_device_per_step\":%.6g,\"bytes_to_host_per_step\":%.6g,\"copies_per_step\":%.4g,"
      "\"backend\":\"%s\",\"threads\":%d%s%s}\n",
      long(n), steps, seconds, n * double(steps) / seconds, sys.neighbors().rebuild_count() - rebuilds_before,
      2.0 * double(d.particle_contacts) / n, double(sys.neighbors().pair_count()) / n, d.kinetic_energy,
      d.max_overlap_ratio, settle, settle_seconds, double(copies.to_device_bytes) / double(steps),
      double(copies.to_host_bytes) / double(steps), double(copies.crossed_calls()) / double(steps), backend_name(),
      backend_parallelism(), breakdown ? "," : "",
      breakdown ? bench::dem_parts_json(sys.timings(), seconds, steps).c_str() : "");
  return 0;
}
