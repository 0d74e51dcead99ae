// The CPU schedule of the fluid grid's loops (core/owned_ranges.hpp): every
// index runs exactly once whatever the team, a thread runs its own block
// when nothing delays it, and takes over a delayed thread's block.
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <thread>
#include <vector>

#include "core/owned_ranges.hpp"

using namespace winnow;

namespace {

// Which thread ran each index (-1: none; -2: more than once).
std::vector<int> runners(std::int64_t count, int owners, int team, int delayed_thread, int* team_size = nullptr) {
  std::vector<int> by(std::size_t(count), -1);
  OwnedRanges ranges(count, owners);
#pragma omp parallel num_threads(team)
  {
    const int me = omp_get_thread_num();
    if (team_size && me == 0) *team_size = omp_get_num_threads();
    if (me == delayed_thread) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ranges.run(me, [&](std::int64_t i) {
      int& slot = by[std::size_t(i)];
      slot = slot == -1 ? me : -2;
    });
  }
  return by;
}

}  // namespace

TEST(OwnedRanges, EveryIndexRunsOnceForAnyTeam) {
  for (std::int64_t count : {0, 1, 7, 231, 2304}) {
    for (int owners : {1, 2, 3, 8, 13}) {
      // (13 owners: more than the object holds, so its cursors are on the heap.)
      // A team smaller than the owners (a nested region, a thread limit):
      // one thread walks every block.
      for (int team : {1, owners}) {
        const std::vector<int> by = runners(count, owners, team, -1);
        for (std::int64_t i = 0; i < count; ++i)
          ASSERT_GE(by[std::size_t(i)], 0) << "index " << i << " of " << count << ", " << owners << " owners, team "
                                           << team << (by[std::size_t(i)] == -1 ? ": not run" : ": run twice");
      }
    }
  }
}

TEST(OwnedRanges, AThreadTakesOverTheBlockOfOneDelayed) {
  // Thread 1 starts 200 ms late (as when it lost its core); thread 0
  // finishes its own 1,000 trivial items in microseconds, then takes
  // thread 1's. Thread 1 finds at most the grab thread 0 was in the middle of.
  const std::int64_t count = 2000;
  int team = 0;
  const std::vector<int> by = runners(count, 2, 2, 1, &team);
  if (team < 2) GTEST_SKIP() << "OpenMP gave a team of one";
  std::int64_t by_zero = 0;
  for (std::int64_t i = 0; i < count; ++i) {
    ASSERT_GE(by[std::size_t(i)], 0) << "index " << i;
    by_zero += by[std::size_t(i)] == 0;
  }
  EXPECT_GE(by_zero, count - count / 16) << "thread 0 did not take over the delayed thread's block";
}

TEST(OwnedRanges, UndelayedThreadsRunTheirOwnBlocks) {
  // Both threads start together on items that take long enough that neither
  // can finish its block before the other starts: each runs its own block's
  // first grab (the block a static schedule would give it). Thread 0 would
  // reach thread 1's block only after 32 items of 5 ms: 160 ms for thread 1
  // to start in.
  const std::int64_t count = 64;
  std::vector<int> by(std::size_t(count), -1);
  int team = 0;
  OwnedRanges ranges(count, 2);
#pragma omp parallel num_threads(2)
  {
    const int me = omp_get_thread_num();
    if (me == 0) team = omp_get_num_threads();
    ranges.run(me, [&](std::int64_t i) {
      by[std::size_t(i)] = me;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    });
  }
  if (team < 2) GTEST_SKIP() << "OpenMP gave a team of one";
  EXPECT_EQ(by[0], 0);
  EXPECT_EQ(by[std::size_t(count / 2)], 1);
}
