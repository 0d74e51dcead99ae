// The device-check build (-DWINNOW_DEVICE_CHECK=ON): device memory that
// host code touches outside a kernel or a copy stops the process, as it
// would misbehave on a GPU. In other builds these tests are skipped.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/device_array.hpp"

using namespace winnow;

namespace {

// Reads one element the way a careless host loop would.
double host_read(const DeviceArray<double>& a) {
  const volatile double* p = a.data();
  return p[0];
}

void host_write(DeviceArray<double>& a) {
  volatile double* p = a.data();
  p[0] = 1.0;
}

}  // namespace

TEST(DeviceCheck, CopiesAndFillsStillWork) {
  if (!kDeviceCheck) GTEST_SKIP() << "not a device-check build";
  DeviceArray<double> a(std::vector<double>{1.0, 2.0, 3.0});
  EXPECT_TRUE(in_device_arena(a.data()));
  EXPECT_EQ(a.to_host(), (std::vector<double>{1.0, 2.0, 3.0}));
  DeviceArray<double> b = a;  // device-to-device copy
  b.fill_zero();
  EXPECT_EQ(b.to_host(), (std::vector<double>{0.0, 0.0, 0.0}));
  EXPECT_EQ(a.to_host()[2], 3.0);
}

// Both mechanisms (protection keys where the CPU has them, mprotect
// otherwise) must trap a read and a write, with the message that says what
// to do. Death tests re-run the binary so each child picks its mechanism.
class DeviceCheckTraps : public testing::TestWithParam<bool> {};

TEST_P(DeviceCheckTraps, HostDereferenceOfDeviceMemoryStopsTheProcess) {
  if (!kDeviceCheck) GTEST_SKIP() << "not a device-check build";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  if (GetParam()) setenv("WINNOW_DEVICE_CHECK_MPROTECT", "1", 1);
  else unsetenv("WINNOW_DEVICE_CHECK_MPROTECT");
  DeviceArray<double> a(std::vector<double>{4.0});
  // The child names its mechanism first: the mprotect run must use it.
  const char* pattern = GetParam() ? "using mprotect.*host code touched device memory outside a kernel"
                                   : "using (protection keys|mprotect).*host code touched device memory outside a kernel";
  EXPECT_DEATH(
      {
        std::fprintf(stderr, "using %s\n", device_check_mechanism());
        host_read(a);
      },
      pattern);
  EXPECT_DEATH(
      {
        std::fprintf(stderr, "using %s\n", device_check_mechanism());
        host_write(a);
      },
      pattern);
  // The same data through the sanctioned path.
  EXPECT_EQ(a.to_host()[0], 4.0);
  unsetenv("WINNOW_DEVICE_CHECK_MPROTECT");
}

INSTANTIATE_TEST_SUITE_P(Mechanism, DeviceCheckTraps, testing::Values(false, true),
                         [](const testing::TestParamInfo<bool>& i) { return i.param ? "mprotect" : "default"; });

// Host memory is never in the arena: the check guards device memory only.
TEST(DeviceCheck, HostMemoryIsOutsideTheArena) {
  if (!kDeviceCheck) GTEST_SKIP() << "not a device-check build";
  std::vector<double> h(1000, 1.0);
  EXPECT_FALSE(in_device_arena(h.data()));
  h[0] = 2.0;  // plain host access is unaffected
  EXPECT_EQ(h[0], 2.0);
}
