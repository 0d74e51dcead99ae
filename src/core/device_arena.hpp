#pragma once
// The device-check build's memory (CPU back end only): one reserved range
// of address space that host code can touch only while a launch, a CCCL
// algorithm or a copy holds it open, so host code that dereferences device
// memory outside a kernel faults at once, as it would on a GPU (where it
// crashes or reads garbage). The fault is reported with the address and a
// backtrace. Used by core/device_memory.cpp when WINNOW_DEVICE_CHECK is set.
//
// Two mechanisms, the first where the CPU has it:
// * memory protection keys (x86 PKU): the arena's pages carry their own key
//   and each thread's access is one register write (WRPKRU), so opening the
//   arena for a kernel's threads costs nanoseconds;
// * mprotect of the whole arena (PROT_NONE when closed), 2 MiB pages to keep
//   the cost down (tens of microseconds per open and close over tens of MiB).
// WINNOW_DEVICE_CHECK_MPROTECT=1 forces the second (to test it).
#include <cstddef>

namespace winnow::device_arena {

// Blocks of a power of two bytes (at least 64), reused after release; the
// arena's metadata lives outside it. Throws std::bad_alloc when the
// reservation (WINNOW_DEVICE_ARENA_GIB, default 64 GiB of address space)
// is exhausted.
void* allocate(std::size_t bytes);
void release(void* p) noexcept;
// Access for the calling thread (nested calls count). Thread-safe.
void open_thread();
void close_thread() noexcept;
// Access for every thread, for work whose threads Winnow does not start
// (CCCL's own OpenMP teams). Thread-safe, reference-counted.
void open_all();
void close_all() noexcept;
bool contains(const void* p) noexcept;
// "protection keys" or "mprotect".
const char* mechanism();

}  // namespace winnow::device_arena
