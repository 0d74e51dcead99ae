// The progress line a long run prints: rates a person can read at any speed.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "formats/progress.hpp"

using namespace winnow;

TEST(Progress, StepRateReadsAtEverySpeed) {
  EXPECT_EQ(format_step_rate(1234.4), "1234 steps/s");
  EXPECT_EQ(format_step_rate(2.54), "2.5 steps/s");
  // A step slower than a second (a million-sphere bed on two cores) was
  // printed as "0 steps/s".
  EXPECT_EQ(format_step_rate(1.0 / 3.42), "3.42 s/step");
  EXPECT_EQ(format_step_rate(0.0), "-- steps/s");
}

TEST(Progress, FinishedLineShowsSecondsPerStepForSlowSteps) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Progress p(1.0, 1.0, f);
  p.finish(0.5, 0, "");  // no step taken: no rate
  std::rewind(f);
  char buf[512] = {};
  ASSERT_NE(std::fgets(buf, sizeof buf, f), nullptr);
  std::fclose(f);
  const std::string line(buf);
  EXPECT_NE(line.find("-- steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("t = 0.5 / 1 s"), std::string::npos) << line;
}
