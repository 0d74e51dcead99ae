#pragma once
// This machine's physical memory, for refusing work that cannot fit before
// allocating it (a case of 10^15 spheres, a skin that lists every pair),
// with a message that says why, instead of std::bad_alloc after minutes.
#include <cstdint>
#include <string>

namespace winnow {

// Physical memory, bytes (sysconf); 0 if the system does not say.
std::uint64_t machine_memory_bytes();

// Empty if `bytes` fits in `memory` (default: this machine's); otherwise
// the sentence "needs about X of memory (HOW), more than this machine's Y"
// to end a message naming the key.
std::string memory_shortfall(double bytes, const std::string& how, double memory = 0.0);

}  // namespace winnow
