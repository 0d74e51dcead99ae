#pragma once
// This process's memory, as the kernel counts it (Linux /proc): for the
// peak memory that run reports and the scale study record.
#include <cstddef>
#include <string>

namespace winnow {

// The largest resident set this process has had (VmHWM), bytes; 0 where
// /proc/self/status cannot be read.
std::size_t peak_resident_bytes();

// "1.23 GB", "456 MB", "12 kB"
std::string format_bytes(double bytes);

}  // namespace winnow
