#pragma once
// Wall-clock time of the parts of a step, for the timing reports
// (docs/performance.md, "Timing reports"). A timed part ends with a device
// synchronisation, so on a GPU it holds its kernels' time, at the price of
// that synchronisation; untimed, the part runs as it is.
#include <chrono>

#include "core/device_memory.hpp"

namespace winnow {

inline double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Runs `f`, adding the seconds it takes (device work included) to `total`
// when `on`.
template <class F>
void timed(bool on, double& total, F&& f) {
  if (!on) {
    f();
    return;
  }
  const double t0 = monotonic_seconds();
  f();
  device_synchronize("timed part");
  total += monotonic_seconds() - t0;
}

}  // namespace winnow
