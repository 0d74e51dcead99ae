// Checkpoint/restart: bit-identical continuation, and refusal of damaged files.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"
#include "formats/section_file.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

std::string scratch_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "winnow_checkpoint_tests";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// The poured box of dem_test_support.hpp: contacts with history, wall
// contacts and list rebuilds all happen.
Scene pour() { return lattice_in_a_box(7, 5, 0.1); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void dump(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string restart_error(const std::string& path) {
  try {
    read_checkpoint(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A run stopped at step k, written to disk, read back into a fresh system
// and continued ends bit-identical to the run that never stopped.
TEST(Checkpoint, RestartAtStepKEndsBitIdentical) {
  const Scene s = pour();
  DemSystem straight = s.make();
  straight.run(2500);

  DemSystem first = s.make();
  first.run(1100);
  const std::string path = scratch_file("pour.wnc");
  write_checkpoint(path, first.save());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  DemSystem second = s.make();
  second.restore(read_checkpoint(path));
  EXPECT_EQ(second.step_count(), 1100);
  second.run(1400);

  EXPECT_GT(straight.neighbors().rebuild_count(), 5);
  EXPECT_GT(straight.diagnostics().particle_contacts, 300);
  EXPECT_EQ(second.time(), straight.time());
  EXPECT_TRUE(same_particle_bits(straight.particles_by_id(), second.particles_by_id()));
  EXPECT_EQ(second.neighbors().rebuild_count(), straight.neighbors().rebuild_count());
}

// Writes `path`: the sections `r` has not taken yet, plus `tag` holding
// `values` (tests rewrite files of older layouts, or damaged ones, so).
template <class T>
void rewrite_with(const SectionReader& r, const std::string& path, const char* tag, const std::vector<T>& values) {
  SectionWriter w({"WINNOWCK", checkpoint_format_version, "Winnow checkpoint"});
  for (const std::string& t : r.tags()) w.section(t, r.view(t));
  w.section(tag, values);
  AtomicFile f(path);
  w.write_to(f);
  f.commit(Durability::synced);
}

// A checkpoint written before the wall springs were split (one w.history
// section: the tangential and rolling spring of each wall contact side by
// side) still restarts, and continues bit for bit.
TEST(Checkpoint, WallSpringsOfBeforeTheSplitStillRestart) {
  const Scene s = pour();  // elastic-plastic rolling: rolling springs at the walls
  DemSystem straight = s.make(), first = s.make();
  straight.run(1600);
  first.run(1100);
  const std::string path = scratch_file("split.wnc"), old = scratch_file("history.wnc");
  write_checkpoint(path, first.save());
  const SectionFileKind kind{"WINNOWCK", checkpoint_format_version, "Winnow checkpoint"};
  SectionReader r(kind, path);
  r.parse();
  const std::vector<Vec3> shear = r.get<Vec3>("w.shear"), rolling = r.get<Vec3>("w.rolling");
  ASSERT_EQ(shear.size(), rolling.size());
  std::vector<ContactHistory> both(shear.size());
  std::size_t rolling_held = 0;
  for (std::size_t k = 0; k < both.size(); ++k) {
    both[k] = {shear[k], rolling[k]};
    rolling_held += norm(rolling[k]) > 0.0;
  }
  EXPECT_GT(rolling_held, 0u);
  rewrite_with(r, old, "w.history", both);
  DemSystem second = s.make();
  second.restore(read_checkpoint(old));
  second.run(500);
  EXPECT_TRUE(same_particle_bits(straight.particles_by_id(), second.particles_by_id()));
}

// A checkpoint written before the partners' forces were stored by pair
// (each pair's reverse slot, nl.rev_slot, in place of the reverse order
// nl.rev_pair) still restarts, and continues bit for bit; a slot outside
// its partner's range is refused.
TEST(Checkpoint, ReverseSlotsOfBeforeThePairOrderStillRestart) {
  const Scene s = pour();
  DemSystem straight = s.make(), first = s.make();
  straight.run(1600);
  first.run(1100);
  const std::string path = scratch_file("pairs.wnc"), old = scratch_file("slots.wnc");
  write_checkpoint(path, first.save());
  const SectionFileKind kind{"WINNOWCK", checkpoint_format_version, "Winnow checkpoint"};
  SectionReader r(kind, path);
  r.parse();
  const std::vector<int> pair = r.get<int>("nl.rev_pair");
  ASSERT_GT(pair.size(), 500u);  // the pour of 1100 steps lists 776 pairs
  std::vector<int> slot(pair.size(), -1);
  for (std::size_t q = 0; q < pair.size(); ++q) slot[std::size_t(pair[q])] = int(q);
  rewrite_with(r, old, "nl.rev_slot", slot);
  DemSystem second = s.make();
  second.restore(read_checkpoint(old));
  second.run(500);
  EXPECT_TRUE(same_particle_bits(straight.particles_by_id(), second.particles_by_id()));

  std::swap(slot[0], slot[slot.size() - 1]);  // two pairs of different partners swap slots
  rewrite_with(r, old, "nl.rev_slot", slot);
  EXPECT_NE(restart_error(old).find("reverse slot is outside its partner's range"), std::string::npos)
      << restart_error(old);

  std::vector<int> swapped = pair;  // the same damage in today's layout
  std::swap(swapped[0], swapped[swapped.size() - 1]);
  rewrite_with(r, old, "nl.rev_pair", swapped);
  EXPECT_NE(restart_error(old).find("the reverse order names a pair outside its partner's range"), std::string::npos)
      << restart_error(old);
}

// The checkpoint streamed from the running system's arrays (state_view, the
// writer's path for runs) is byte for byte the file written from its host
// copy (save), for a state with pair and wall histories and elastic-plastic
// rolling springs: the two lists of fields cannot drift apart unnoticed.
// A consistency test; the restart tests check that the file is right.
TEST(Checkpoint, StreamedFromTheRunningSystemIsTheFileOfItsSavedState) {
  const Scene s = pour();
  DemSystem sys = s.make();
  sys.run(1100);
  ASSERT_GT(sys.diagnostics().particle_contacts, 100);
  const std::string saved = scratch_file("saved.wnc"), streamed = scratch_file("streamed.wnc");
  write_checkpoint(saved, sys.save());
  write_checkpoint(streamed, sys.state_view());
  const std::string a = slurp(saved), b = slurp(streamed);
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "sizes " << a.size() << " and " << b.size();
}
TEST(Checkpoint, DamagedFilesAreRefusedWithTheReason) {
  DemSystem sys = pour().make();
  sys.run(200);
  const std::string good = scratch_file("good.wnc");
  write_checkpoint(good, sys.save());
  const std::string bytes = slurp(good);

  const std::string bad = scratch_file("bad.wnc");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  dump(bad, flipped);
  EXPECT_NE(restart_error(bad).find("checksum mismatch"), std::string::npos) << restart_error(bad);

  dump(bad, bytes.substr(0, bytes.size() * 2 / 3));
  EXPECT_NE(restart_error(bad).find("truncated"), std::string::npos) << restart_error(bad);

  dump(bad, "this is not a checkpoint at all, just some text");
  EXPECT_NE(restart_error(bad).find("not a Winnow checkpoint"), std::string::npos) << restart_error(bad);

  std::string newer = bytes;
  newer[8] = char(checkpoint_format_version + 1);
  dump(bad, newer);
  const std::string expected = "format version " + std::to_string(checkpoint_format_version + 1) +
                               "; this Winnow reads version " + std::to_string(checkpoint_format_version);
  EXPECT_NE(restart_error(bad).find(expected), std::string::npos)
      << restart_error(bad);

  EXPECT_NE(restart_error(scratch_file("missing.wnc")).find("No such file"), std::string::npos);
  EXPECT_EQ(restart_error(good), "");
}

// A file whose checksum holds but whose state is not one a run writes — a
// NaN position, a zero radius — is refused by the reader with the particle
// named, before a restore hands it to a kernel (the reader fuzzer found a
// NaN position reaching the feed's overlap grid: docs/fuzzing.md).
TEST(Checkpoint, NonFiniteOrNonPositiveParticleValuesAreRefused) {
  DemSystem sys = pour().make();
  sys.run(20);
  const std::string bad = scratch_file("nonfinite.wnc");
  DemState s = sys.save();
  s.particles.pos[7].y = NAN;
  write_checkpoint(bad, s);
  EXPECT_NE(restart_error(bad).find("particle 7 (id " + std::to_string(s.particles.id[7]) +
                                    ") has a non-finite position"),
            std::string::npos)
      << restart_error(bad);
  s = sys.save();
  s.particles.vel[3].x = INFINITY;
  write_checkpoint(bad, s);
  EXPECT_NE(restart_error(bad).find("non-finite position, velocity or spin"), std::string::npos) << restart_error(bad);
  s = sys.save();
  s.particles.radius[5] = 0.0;
  write_checkpoint(bad, s);
  EXPECT_NE(restart_error(bad).find("particle 5"), std::string::npos) << restart_error(bad);
  EXPECT_NE(restart_error(bad).find("must be positive"), std::string::npos) << restart_error(bad);
}

// A checkpoint does not fit a case with other walls or another time step.
TEST(Checkpoint, MismatchedCaseIsRefused) {
  DemSystem sys = pour().make();
  const DemState state = sys.save();
  Scene fewer_walls = pour();
  fewer_walls.walls.pop_back();
  DemSystem other = fewer_walls.make();
  EXPECT_THROW(other.restore(state), std::invalid_argument);
  Scene other_dt = pour();
  other_dt.settings.time_step *= 0.5;
  DemSystem other2 = other_dt.make();
  EXPECT_THROW(other2.restore(state), std::invalid_argument);
}

// Through `winnow dem`: a case run to t1 and restarted from its checkpoint
// to t2 ends where the case run straight to t2 ends, bit for bit, and the
// frame series continues.
TEST(Checkpoint, RestartThroughTheRunDriver) {
  const DemCase c = read_dem_case(std::string(WINNOW_SOURCE_DIR) + "/cases/settling_bed/case.toml");
  std::FILE* quiet = std::fopen("/dev/null", "w");
  RunOptions straight;
  straight.output_directory = scratch_file("straight");
  straight.end_time = 0.05;
  run_dem_case(c, straight, quiet);
  RunOptions first = straight;
  first.output_directory = scratch_file("split");
  first.end_time = 0.03;
  run_dem_case(c, first, quiet);
  RunOptions second = first;
  second.end_time = 0.05;
  second.restart_file = first.output_directory + "/checkpoint.wnc";
  const RunSummary r = run_dem_case(c, second, quiet);
  std::fclose(quiet);
  const DemState a = read_checkpoint(straight.output_directory + "/checkpoint.wnc");
  const DemState b = read_checkpoint(second.output_directory + "/checkpoint.wnc");
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_TRUE(same_particle_bits(a.particles, b.particles));
  EXPECT_EQ(r.frames, 4);  // t = 0, 0.02 (first run), 0.04, 0.05 (restarted run)
  const std::string pvd = slurp(second.output_directory + "/particles.pvd");
  EXPECT_NE(pvd.find("particles_000001.vtp"), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("particles_000003.vtp"), std::string::npos) << pvd;
}
