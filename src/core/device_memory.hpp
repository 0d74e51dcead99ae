#pragma once
// Raw allocation and copies in the memory space where kernels run: GPU memory
// in a CUDA build, ordinary (64-byte aligned) host memory otherwise. Host-only
// code uses these through DeviceArray and never dereferences device memory.
//
// Every host<->device copy goes through here and is counted (relaxed atomics,
// always on; docs/architecture.md, "Transfer budget"). In the device-check
// build (-DWINNOW_DEVICE_CHECK=ON, CPU only) device memory is a protected
// arena that host code can touch only inside a launch or a copy: a stray host
// dereference stops the process with a message (core/device_arena.cpp).
#include <cstddef>
#include <cstdint>

namespace winnow {

void* device_allocate(std::size_t bytes);
// `bytes`: what device_allocate was asked for (it keeps the count of the
// device memory in use).
void device_free(void* p, std::size_t bytes) noexcept;
void copy_host_to_device(void* dst, const void* src, std::size_t bytes);
void copy_device_to_host(void* dst, const void* src, std::size_t bytes);
void copy_device_to_device(void* dst, const void* src, std::size_t bytes);
void device_fill_zero(void* dst, std::size_t bytes);
// Waits for queued kernels; throws with the back end's message on a kernel fault.
void device_synchronize(const char* where);
// "cuda" or "openmp".
const char* backend_name();
// OpenMP threads on the CPU back end; CUDA multiprocessors on the GPU.
int backend_parallelism();
// Empty, or why a second process cannot use this GPU beside a first (its
// compute mode is exclusive-process or prohibited): `winnow run` puts the
// CFD solver and the DEM server on the GPU in two processes. Always empty
// on the CPU back end.
const char* gpu_sharing_problem();

// What has crossed between host and device memory since the process
// started, and what was allocated. Differences of two readings give the
// cost of a stretch of work (operator-).
struct TransferCounters {
  std::uint64_t to_device_bytes = 0, to_device_calls = 0;
  std::uint64_t to_host_bytes = 0, to_host_calls = 0;
  std::uint64_t device_copy_bytes = 0, device_copy_calls = 0;  // device to device (no bus crossing)
  std::uint64_t allocations = 0, allocated_bytes = 0;
  std::uint64_t crossed_bytes() const { return to_device_bytes + to_host_bytes; }
  std::uint64_t crossed_calls() const { return to_device_calls + to_host_calls; }
};
TransferCounters transfer_counters();
TransferCounters operator-(const TransferCounters& a, const TransferCounters& b);
TransferCounters operator+(const TransferCounters& a, const TransferCounters& b);
// Device memory held now by device_allocate's callers, and the most it has
// held since the process started (on the CPU back end: the part of the
// process's memory that is "device" arrays; the rest is host code's).
struct DeviceMemoryUse {
  std::uint64_t in_use_bytes = 0, peak_bytes = 0;
};
DeviceMemoryUse device_memory_use();
// A copy CCCL makes by itself (a reduction's result read back by the host):
// the algorithm wrappers report it here so the counters miss nothing.
void count_implicit_to_host(std::size_t bytes);

// Debug option for kernel faults: with WINNOW_SYNC_LAUNCHES=1 in the
// environment, every launch waits for its kernel and a fault is reported
// with the file and line of the launch (a GPU otherwise reports it at the
// next copy or allocation, blamed on the wrong call). Read once.
bool sync_after_launches();

// True if p lies in the device-check build's protected arena (always false
// in other builds), and the mechanism that protects it ("none" there).
bool in_device_arena(const void* p);
const char* device_check_mechanism();

// The device-check build's access window. While a DeviceAccess lives, the
// thread that made it may touch device memory (a launch makes one in each
// of its threads, a copy in its own); a DeviceAccessAll opens it to every
// thread, for CCCL algorithms whose OpenMP teams Winnow does not start.
// Outside, any touch traps. No-ops in other builds.
#if defined(WINNOW_DEVICE_CHECK)
constexpr bool kDeviceCheck = true;
void open_device_access();
void close_device_access() noexcept;
void open_device_access_all();
void close_device_access_all() noexcept;
struct DeviceAccess {
  DeviceAccess() { open_device_access(); }
  ~DeviceAccess() { close_device_access(); }
  DeviceAccess(const DeviceAccess&) = delete;
  DeviceAccess& operator=(const DeviceAccess&) = delete;
};
struct DeviceAccessAll {
  DeviceAccessAll() { open_device_access_all(); }
  ~DeviceAccessAll() { close_device_access_all(); }
  DeviceAccessAll(const DeviceAccessAll&) = delete;
  DeviceAccessAll& operator=(const DeviceAccessAll&) = delete;
};
#else
constexpr bool kDeviceCheck = false;
struct DeviceAccess {
  DeviceAccess() {}  // user-provided: no unused-variable warning at call sites
};
struct DeviceAccessAll {
  DeviceAccessAll() {}
};
#endif

}  // namespace winnow
