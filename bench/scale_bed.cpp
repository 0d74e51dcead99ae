// The scale study's beds (issue 15; bench/README.md, "scale"): the large
// fluidized bed of cases/large_bed (He et al. 2020, section 3.2: spheres of
// 4 mm, 16 lattice layers settled to about 8 d deep) made wider by tiling.
// One tile, 36 x 36 x 16 spheres on a 48 d floor with periodic sides, is
// poured and settled once; a bed of K x K tiles (20,736 K^2 spheres, a
// floor of 48 K d; K = 8 is the paper's 384 d floor) is the settled tile
// repeated, which is seamless because the tile is periodic, less the
// spheres within a radius of the outer walls.
//
//   scale_bed tile OUT.wnc [--steps N]         pour and settle the tile
//   scale_bed bed TILE.wnc --copies K --out F  a K x K bed as a checkpoint (for
//                                              cases/large_bed/make_bed.py --checkpoint)
//   scale_bed dem TILE.wnc --copies K [--steps S] [--warmup W]
//                                              time the DEM-only bed: one JSON line
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "core/device_memory.hpp"
#include "core/memory_usage.hpp"
#include "dem/dem_system.hpp"
#include "dem_parts_json.hpp"
#include "formats/checkpoint.hpp"

using namespace winnow;

namespace {

constexpr double kD = 0.004, kR = 0.002;       // m
constexpr double kTile = 48 * kD;              // m, a tile's floor side
constexpr double kHeight = 192 * kD;           // m, the box height
constexpr int kRows = 36, kLayers = 16;        // a tile's lattice
constexpr double kDt = 6e-5;                   // s (Table 1)

// cases/large_bed's spheres and walls; the pour settles with e = 0.3.
std::vector<Material> materials(double restitution) {
  Material m;
  m.young_modulus = 1e7;
  m.poisson_ratio = 0.3;
  m.density = 2700.0;
  m.restitution = restitution;
  m.friction = 0.3;
  m.rolling_friction = 0.01;
  Material w = m;
  m.name = "spheres";
  w.name = "walls";
  return {m, w};
}

DemSettings settings(const PeriodicBox& periodic) {
  DemSettings s;
  s.time_step = kDt;
  s.skin = 0.25 * kD;  // the case file's default
  s.contact.rolling = RollingModel::constant_torque;
  s.periodic = periodic;
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int make_tile(const std::string& out, long steps) {
  const double spacing = 4.0 * kD / 3.0;
  HostParticles p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-0.0004, 0.0004);
  for (int k = 0; k < kLayers; ++k)
    for (int j = 0; j < kRows; ++j)
      for (int i = 0; i < kRows; ++i) {
        const Vec3 x{spacing * (i + 0.5) + jitter(rng), spacing * (j + 0.5) + jitter(rng),
                     spacing * (k + 0.5) + jitter(rng)};
        p.add(x, {}, kR, 2700.0, 0, std::int64_t(p.size()));
      }
  PeriodicBox box;
  box.periodic[0] = box.periodic[1] = true;
  box.lo = {0, 0, 0};
  box.hi = {kTile, kTile, kHeight};
  std::vector<Wall> planes = box_planes({0, 0, 0}, {kTile, kTile, kHeight}, 1);
  std::vector<Wall> floor_and_top(planes.begin() + 4, planes.end());  // no walls across the periodic axes
  DemSystem sys(p, floor_and_top, materials(0.3), {}, settings(box));
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) {
    sys.step();
    if ((s + 1) % 500 == 0)
      std::fprintf(stderr, "tile: step %ld / %ld, %.0f s\n", s + 1, steps, seconds_since(t0));
  }
  const Diagnostics d = sys.diagnostics();
  write_checkpoint(out, sys.state_view(), stderr);
  std::fprintf(stderr, "tile: %zu spheres settled for %ld steps (%.3g s), kinetic energy %.3g J -> %s\n", p.size(),
               steps, double(steps) * kDt, d.kinetic_energy, out.c_str());
  return 0;
}

// The settled tile repeated K x K times, at rest, without the spheres
// within a radius of the outer walls.
HostParticles tiled_bed(const std::string& tile_file, int copies) {
  const DemState tile = read_checkpoint(tile_file);
  HostParticles bed;
  const double side = copies * kTile;
  for (int tj = 0; tj < copies; ++tj)
    for (int ti = 0; ti < copies; ++ti)
      for (std::size_t k = 0; k < tile.particles.size(); ++k) {
        const Vec3 x = tile.particles.pos[k] + Vec3{ti * kTile, tj * kTile, 0.0};
        const double r = tile.particles.radius[k];
        if (x.x < r || x.y < r || x.x > side - r || x.y > side - r) continue;
        bed.add(x, {}, r, 2700.0, 0, std::int64_t(bed.size()));
      }
  return bed;
}

std::vector<Wall> bed_walls(int copies) { return box_planes({0, 0, 0}, {copies * kTile, copies * kTile, kHeight}, 1); }

int write_bed(const std::string& tile_file, int copies, const std::string& out) {
  const HostParticles bed = tiled_bed(tile_file, copies);
  DemSystem sys(bed, bed_walls(copies), materials(0.9), {}, settings({}));
  write_checkpoint(out, sys.state_view(), stderr);
  std::fprintf(stderr, "bed: %zu spheres, %d x %d tiles -> %s\n", bed.size(), copies, copies, out.c_str());
  return 0;
}

int time_dem(const std::string& tile_file, int copies, long warmup, long steps) {
  auto t0 = std::chrono::steady_clock::now();
  DemSystem sys(tiled_bed(tile_file, copies), bed_walls(copies), materials(0.9), {}, settings({}));
  const double setup = seconds_since(t0);
  sys.run(warmup);
  sys.enable_timing(true);
  const long rebuilds = sys.neighbors().rebuild_count();
  const TransferCounters copies_before = transfer_counters();
  t0 = std::chrono::steady_clock::now();
  sys.run(steps);
  device_synchronize("timed steps");
  const double seconds = seconds_since(t0);
  const TransferCounters moved = transfer_counters() - copies_before;
  const DemTimings& t = sys.timings();
  const double n = double(sys.particles().size()), per = 1.0 / double(steps);
  const double peak = double(peak_resident_bytes());
  std::printf(
      "{\"benchmark\":\"scale\",\"kind\":\"dem\",\"particles\":%.0f,\"copies\":%d,\"steps\":%ld,\"warmup\":%ld,"
      "\"seconds\":%.6g,\"step_seconds\":%.6g,\"ns_per_particle_step\":%.6g,\"setup_seconds\":%.4g,"
      "\"neighbor_list_rebuilds\":%ld,\"peak_resident_bytes\":%.0f,\"bytes_per_particle\":%.1f,"
      "\"device_bytes_per_particle\":%.1f,\"device_peak_bytes_per_particle\":%.1f,"
      "\"copied_bytes_per_step\":%.4g,%s}\n",
      n, copies, steps, warmup, seconds, seconds * per, 1e9 * seconds / (n * double(steps)), setup,
      sys.neighbors().rebuild_count() - rebuilds, peak, peak / n, double(device_memory_use().in_use_bytes) / n,
      double(device_memory_use().peak_bytes) / n,
      double(moved.to_device_bytes + moved.to_host_bytes) * per, bench::dem_parts_json(t, seconds, steps).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The scale study's beds: cases/large_bed made wider by tiling one settled periodic tile"};
  app.require_subcommand(1);
  std::string tile_file, out;
  long steps = 4167, warmup = 5, timed = 20;
  int copies = 1;
  CLI::App* tile = app.add_subcommand("tile", "Pour and settle the tile (36 x 36 x 16 spheres, periodic sides)");
  tile->add_option("out", out, "Checkpoint to write")->required();
  tile->add_option("--steps", steps, "Settling steps (default 4167: 0.25 s)")->check(CLI::PositiveNumber);
  CLI::App* bed = app.add_subcommand("bed", "Write a K x K bed as a checkpoint");
  bed->add_option("tile", tile_file, "The tile's checkpoint")->required()->check(CLI::ExistingFile);
  bed->add_option("--copies", copies, "K: tiles along each side")->required()->check(CLI::PositiveNumber);
  bed->add_option("--out", out, "Checkpoint to write")->required();
  CLI::App* dem = app.add_subcommand("dem", "Time the DEM-only K x K bed (one JSON line on stdout)");
  dem->add_option("tile", tile_file, "The tile's checkpoint")->required()->check(CLI::ExistingFile);
  dem->add_option("--copies", copies, "K: tiles along each side")->required()->check(CLI::PositiveNumber);
  dem->add_option("--warmup", warmup, "Untimed steps first")->check(CLI::NonNegativeNumber);
  dem->add_option("--steps", timed, "Timed steps")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (tile->parsed()) return make_tile(out, steps);
  if (bed->parsed()) return write_bed(tile_file, copies, out);
  return time_dem(tile_file, copies, warmup, timed);
}
