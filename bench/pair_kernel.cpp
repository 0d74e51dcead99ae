// The pair kernel alone, on the settled bed of bench/liggghts/bed.in
// (dem_bed's bed): settles --settle steps, then evaluates the forces of
// the same state --repeats times without advancing the springs
// (DemSystem::recompute_forces, history step 0) and prints one JSON line
// with the fastest evaluation of each kernel. The state does not move, so
// two builds compare on the same pairs and contacts: a kernel change is
// measured without the trajectory (and list rebuilds) it would change.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "benchmark_bed.hpp"
#include "core/device_memory.hpp"
#include "dem/dem_system.hpp"

using namespace winnow;

int main(int argc, char** argv) {
  CLI::App app{"Winnow pair-kernel benchmark (prints one JSON line)"};
  long particles = 102400, settle = 10000, repeats = 50;
  app.add_option("--particles", particles, "Number of spheres (80 x 80 lattice layers)")->check(CLI::PositiveNumber);
  app.add_option("--settle", settle, "Settling steps before timing")->check(CLI::NonNegativeNumber);
  app.add_option("--repeats", repeats, "Force evaluations timed")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  const bench::LiggghtsBed bed = bench::liggghts_bed(particles);
  DemSettings s;
  s.time_step = 6e-5;
  s.skin = 0.001;
  s.gravity = {0, 0, -9.81};
  s.contact.rolling = RollingModel::constant_torque;
  DemSystem sys(bed.particles, bed.walls, bed.materials, {}, s);
  const auto t0 = std::chrono::steady_clock::now();
  sys.run(settle);
  device_synchronize("settle");
  std::fprintf(stderr, "settled %ld steps in %.1f s\n", settle, bench::seconds_since(t0));

  sys.enable_timing(true);
  double pair_best = 1e300, sum_best = 1e300;
  for (long r = 0; r < repeats; ++r) {
    const DemTimings before = sys.timings();
    sys.recompute_forces();
    const DemTimings& after = sys.timings();
    pair_best = std::min(pair_best, after.pair_forces - before.pair_forces);
    sum_best = std::min(sum_best, after.wall_forces_and_sum - before.wall_forces_and_sum);
  }
  const Diagnostics d = sys.diagnostics();
  const double n = double(sys.particles().size());
  const double pairs = double(sys.neighbors().pair_count());
  const double threads = backend_parallelism();
  std::printf(
      "{\"benchmark\":\"pair_kernel\",\"particles\":%ld,\"repeats\":%ld,\"pair_kernel_seconds\":%.6g,"
      "\"sum_kernel_seconds\":%.6g,\"listed_pairs\":%.0f,\"contacts\":%ld,"
      "\"pair_kernel_ns_per_listed_pair_and_thread\":%.4g,\"pair_kernel_ns_per_contact_and_thread\":%.4g,"
      "\"backend\":\"%s\",\"threads\":%d}\n",
      long(n), repeats, pair_best, sum_best, pairs, long(d.particle_contacts), pair_best * threads * 1e9 / pairs,
      pair_best * threads * 1e9 / double(d.particle_contacts), backend_name(), backend_parallelism());
  return 0;
}
