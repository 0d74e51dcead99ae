// The transfer budget (docs/architecture.md, "Transfer budget"): what
// crosses between host and device memory in each part of a run, counted by
// core/device_memory. On a GPU every crossing is a PCIe copy and a
// synchronisation, so the DEM step, the neighbour-list rebuild, insertion,
// outlets and the coupled CFD step may move only what they must. Each test
// runs the same work beside a bed of two sizes: the crossing must not grow
// with the particles that take no part (no per-particle array crosses).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "coupling/fluid_coupling.hpp"
#include "coupling_test_support.hpp"
#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "formats/checkpoint.hpp"
#include "formats/frame_writer.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double r = 1e-3;

// A resting simple-cubic bed of n x n x layers spheres of radius r on the
// floor z = 0, touching (spacing 2r), under gravity.
Scene resting_bed(int n, int layers) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  s.settings.gravity = {0, 0, -9.81};
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) s.add_sphere({(2 * i + 1) * r, (2 * j + 1) * r, (2 * k + 1) * r}, {}, r);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
  s.settings.skin = 0.5 * r;
  return s;
}

// What crossed while f ran.
template <class F>
TransferCounters crossed_during(F&& f) {
  const TransferCounters before = transfer_counters();
  f();
  return transfer_counters() - before;
}

}  // namespace

// Steps without a rebuild read one 4-byte flag (has any particle moved half
// the skin?) and nothing else, whatever the particle count.
TEST(TransferBudget, DemStepWithoutRebuildReadsOneFlag) {
  for (int n : {10, 30}) {
    Scene s = resting_bed(n, 2);
    DemSystem sys = s.make();
    sys.run(5);
    const long builds = sys.neighbors().rebuild_count();
    const TransferCounters t = crossed_during([&] { sys.run(100); });
    ASSERT_EQ(sys.neighbors().rebuild_count(), builds) << "the bed must rest (no rebuild) for this budget";
    EXPECT_EQ(t.to_device_bytes, 0u) << n * n * 2 << " spheres";
    EXPECT_EQ(t.to_host_calls, 100u) << n * n * 2 << " spheres";
    EXPECT_EQ(t.to_host_bytes, 100u * sizeof(int)) << n * n * 2 << " spheres";
  }
}

// A rebuild (sort, cell table, pair list, history carried over, reverse
// list) stays on the device: a few scalars cross (the bounding box, the
// scans' totals), the same number for 200 and 1800 spheres.
TEST(TransferBudget, NeighbourListRebuildMovesOnlyScalars) {
  std::uint64_t bytes[2] = {}, calls[2] = {};
  int k = 0;
  for (int n : {10, 30}) {
    Scene s = resting_bed(n, 2);
    DemSystem sys = s.make();
    const TransferCounters t = crossed_during([&] { sys.rebuild_neighbor_list(); });
    bytes[k] = t.crossed_bytes();
    calls[k] = t.crossed_calls();
    ++k;
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  EXPECT_EQ(calls[0], calls[1]);
  EXPECT_LE(bytes[1], 256u) << "a rebuild should cross a few scalars only";
}

// A feed above a resting bed: the step that inserts copies the new spheres
// up and the spheres near the feed region down (none here), not the bed.
TEST(TransferBudget, InsertionCopiesTheBatchNotTheBed) {
  std::uint64_t bytes[2] = {};
  long inserted[2] = {};
  int k = 0;
  for (int n : {10, 30}) {
    Scene s = resting_bed(n, 2);
    InsertionSpec feed;
    feed.material = 0;
    feed.size = SizeDistribution::fixed(2 * r);
    feed.density = 2500.0;
    feed.lo = {0.0, 0.0, 0.05};
    feed.hi = {0.02, 0.02, 0.06};
    feed.rate = 2e5;  // about 2 spheres per step of 8.6 us
    feed.seed = 7;
    s.settings.insertions.push_back(feed);
    DemSystem sys = s.make();
    const TransferCounters t = crossed_during([&] { sys.run(20); });
    inserted[k] = sys.inserters()[0].inserted();
    bytes[k] = t.crossed_bytes();
    ++k;
  }
  ASSERT_GT(inserted[0], 0);
  EXPECT_EQ(inserted[0], inserted[1]);
  EXPECT_EQ(bytes[0], bytes[1]) << "the crossing grew with the bed, which the feed never touches";
  // Each inserted sphere uploads its state (7 vectors, radius, mass,
  // material, id: 196 bytes) and its wall-contact slots.
  EXPECT_LE(bytes[1], std::uint64_t(inserted[1]) * 512u + 20u * 256u);
}

// An outlet under a falling column beside a resting bed: the step that
// takes spheres copies their outlet numbers and masses (9 bytes each), not
// the bed's flags and masses.
TEST(TransferBudget, OutletCopiesOnlyWhatItTakes) {
  std::uint64_t bytes[2] = {};
  long taken[2] = {};
  int k = 0;
  for (int n : {10, 30}) {
    Scene s = resting_bed(n, 1);
    // 5 m/s down into an outlet box 1 mm above the floor: about 7 arrive in 400 steps.
    for (int i = 0; i < 20; ++i) s.add_sphere({-0.05, 0.0, 0.021 + 0.0025 * i}, {0, 0, -5.0}, r);
    Outlet o;
    o.kind = OutletKind::box;
    o.lo = {-0.06, -0.01, 0.005};
    o.hi = {-0.04, 0.01, 0.02};
    s.settings.outlets.push_back(o);
    DemSystem sys = s.make();
    const TransferCounters t = crossed_during([&] { sys.run(400); });
    taken[k] = sys.outlet_totals().count[0];
    bytes[k] = t.crossed_bytes();
    ++k;
  }
  ASSERT_GT(taken[0], 0);
  EXPECT_EQ(taken[0], taken[1]);
  EXPECT_EQ(bytes[0], bytes[1]) << "the crossing grew with the bed, which no outlet holds";
}

namespace {

FluidState rising_gas(std::size_t cells) {
  FluidState f;
  f.velocity.assign(cells, Vec3{0, 0, 0.5});
  Mat3 zero;
  for (double& g : zero.m) g = 0.0;
  f.velocity_gradient.assign(cells, zero);
  f.pressure_gradient.assign(cells, Vec3{0, 0, -1.2 * 9.81});
  f.density = 1.2;
  f.viscosity = 1.8e-5;
  return f;
}

}  // namespace

// One coupled CFD step (fields in, sub-steps, cell results out) moves the
// protocol's per-cell arrays — 15 doubles per cell up (u, grad u, grad p),
// 8 down (eps, drag coefficient, source, particle velocity) — plus a few
// scalars per sub-step, whatever the particle count.
TEST(TransferBudget, CoupledStepMovesOnlyTheCellArrays) {
  const int nx = 6, ny = 6, nz = 4;
  const double h = 6 * r;
  const std::size_t cells = std::size_t(nx) * ny * nz;
  std::uint64_t up[2] = {}, down[2] = {};
  int k = 0;
  for (int n : {10, 16}) {
    Scene s = resting_bed(n, 2);
    DemSystem dem = s.make();
    CouplingSettings cs;
    FluidCoupling coupling(dem, cs);
    coupling.set_mesh(uniform_box_mesh(nx, ny, nz, h), 10 * dem.time_step());
    ASSERT_EQ(coupling.substeps(), 10);
    coupling.set_fluid(rising_gas(cells));
    coupling.advance();  // the first step may rebuild as the gas lifts the bed
    const long builds = dem.neighbors().rebuild_count();
    const TransferCounters t = crossed_during([&] {
      coupling.set_fluid(rising_gas(cells));
      coupling.advance();
      (void)coupling.cell_results().download();
    });
    ASSERT_EQ(dem.neighbors().rebuild_count(), builds);
    up[k] = t.to_device_bytes;
    down[k] = t.to_host_bytes;
    ++k;
  }
  EXPECT_EQ(up[0], cells * 15 * sizeof(double));
  EXPECT_EQ(up[0], up[1]);
  EXPECT_EQ(down[0], down[1]) << "the crossing grew with the particles";
  const std::uint64_t cell_down = cells * 8 * sizeof(double);
  ASSERT_GE(down[0], cell_down);
  EXPECT_LE(down[0] - cell_down, 10u * 64u) << "more than a few scalars per sub-step crossed";
}

// Between output times nothing per-particle crosses; a frame and a
// checkpoint copy the particles when (and only when) they are written.
TEST(TransferBudget, FramesAndCheckpointsCopyOnlyWhenWritten) {
  Scene s = resting_bed(10, 2);
  DemSystem sys = s.make();
  const std::size_t n = sys.particles().size();
  const std::string dir = (std::filesystem::temp_directory_path() / "winnow_transfer_frames").string();
  std::filesystem::remove_all(dir);
  FrameWriter frames(dir, 0.0);
  const TransferCounters steps = crossed_during([&] { sys.run(50); });
  EXPECT_LE(steps.crossed_bytes(), 50u * sizeof(int));
  const TransferCounters frame = crossed_during([&] { frames.write(sys); });
  EXPECT_GE(frame.to_host_bytes, n * 3 * sizeof(Vec3)) << "a frame holds positions, velocities and spins";
  EXPECT_EQ(frame.to_device_bytes, 0u);
  const TransferCounters save = crossed_during([&] { write_checkpoint(dir + "/c.wnc", sys.save()); });
  EXPECT_GE(save.to_host_bytes, n * 7 * sizeof(Vec3));
  EXPECT_EQ(save.to_device_bytes, 0u);
  // Streamed from the device arrays: the same bytes cross, in chunks.
  const TransferCounters stream = crossed_during([&] { write_checkpoint(dir + "/s.wnc", sys.state_view()); });
  EXPECT_EQ(stream.to_host_bytes, save.to_host_bytes);
  EXPECT_EQ(stream.to_device_bytes, 0u);
  std::filesystem::remove_all(dir);
}

// The device memory in use is counted at every allocation and release
// (what the run logs and bench/scale_bed report as device arrays): an
// array adds its bytes, growing it replaces them, freeing it gives them
// back; the high-water mark keeps the most held.
TEST(TransferBudget, DeviceMemoryInUseIsCountedAndGivenBack) {
  const std::uint64_t before = device_memory_use().in_use_bytes;
  {
    DeviceArray<Vec3> a(1000);
    EXPECT_EQ(device_memory_use().in_use_bytes, before + 1000 * sizeof(Vec3));
    a.resize(3000);
    EXPECT_EQ(device_memory_use().in_use_bytes, before + 3000 * sizeof(Vec3));
    a.resize(10);  // capacity kept: nothing changes hands
    EXPECT_EQ(device_memory_use().in_use_bytes, before + 3000 * sizeof(Vec3));
    EXPECT_GE(device_memory_use().peak_bytes, before + 3000 * sizeof(Vec3));
  }
  EXPECT_EQ(device_memory_use().in_use_bytes, before);
}
