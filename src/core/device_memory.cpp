#include "core/device_memory.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#else
#include <omp.h>
#endif
#if defined(WINNOW_DEVICE_CHECK)
#include "core/device_arena.hpp"
#endif

namespace winnow {

namespace {

// Relaxed atomics: a few nanoseconds per copy, against copies of at least
// a microsecond on either back end.
struct Counters {
  std::atomic<std::uint64_t> to_device_bytes{0}, to_device_calls{0}, to_host_bytes{0}, to_host_calls{0},
      device_copy_bytes{0}, device_copy_calls{0}, allocations{0}, allocated_bytes{0};
};
Counters counters;

void count(std::atomic<std::uint64_t>& bytes, std::atomic<std::uint64_t>& calls, std::size_t n) {
  bytes.fetch_add(n, std::memory_order_relaxed);
  calls.fetch_add(1, std::memory_order_relaxed);
}

// Device memory in use and its high-water mark (relaxed: a statistic).
std::atomic<std::uint64_t> in_use{0}, peak{0};
void count_allocation(std::size_t bytes) {
  count(counters.allocated_bytes, counters.allocations, bytes);
  const std::uint64_t now = in_use.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  std::uint64_t seen = peak.load(std::memory_order_relaxed);
  while (now > seen && !peak.compare_exchange_weak(seen, now, std::memory_order_relaxed)) {
  }
}
void count_release(void* p, std::size_t bytes) {
  if (p) in_use.fetch_sub(bytes, std::memory_order_relaxed);
}

}  // namespace

DeviceMemoryUse device_memory_use() {
  return {in_use.load(std::memory_order_relaxed), peak.load(std::memory_order_relaxed)};
}

TransferCounters transfer_counters() {
  TransferCounters t;
  t.to_device_bytes = counters.to_device_bytes.load(std::memory_order_relaxed);
  t.to_device_calls = counters.to_device_calls.load(std::memory_order_relaxed);
  t.to_host_bytes = counters.to_host_bytes.load(std::memory_order_relaxed);
  t.to_host_calls = counters.to_host_calls.load(std::memory_order_relaxed);
  t.device_copy_bytes = counters.device_copy_bytes.load(std::memory_order_relaxed);
  t.device_copy_calls = counters.device_copy_calls.load(std::memory_order_relaxed);
  t.allocations = counters.allocations.load(std::memory_order_relaxed);
  t.allocated_bytes = counters.allocated_bytes.load(std::memory_order_relaxed);
  return t;
}

TransferCounters operator-(const TransferCounters& a, const TransferCounters& b) {
  TransferCounters d;
  d.to_device_bytes = a.to_device_bytes - b.to_device_bytes;
  d.to_device_calls = a.to_device_calls - b.to_device_calls;
  d.to_host_bytes = a.to_host_bytes - b.to_host_bytes;
  d.to_host_calls = a.to_host_calls - b.to_host_calls;
  d.device_copy_bytes = a.device_copy_bytes - b.device_copy_bytes;
  d.device_copy_calls = a.device_copy_calls - b.device_copy_calls;
  d.allocations = a.allocations - b.allocations;
  d.allocated_bytes = a.allocated_bytes - b.allocated_bytes;
  return d;
}

TransferCounters operator+(const TransferCounters& a, const TransferCounters& b) {
  TransferCounters s;
  s.to_device_bytes = a.to_device_bytes + b.to_device_bytes;
  s.to_device_calls = a.to_device_calls + b.to_device_calls;
  s.to_host_bytes = a.to_host_bytes + b.to_host_bytes;
  s.to_host_calls = a.to_host_calls + b.to_host_calls;
  s.device_copy_bytes = a.device_copy_bytes + b.device_copy_bytes;
  s.device_copy_calls = a.device_copy_calls + b.device_copy_calls;
  s.allocations = a.allocations + b.allocations;
  s.allocated_bytes = a.allocated_bytes + b.allocated_bytes;
  return s;
}

void count_implicit_to_host(std::size_t bytes) { count(counters.to_host_bytes, counters.to_host_calls, bytes); }

bool sync_after_launches() {
  static const bool on = [] {
    const char* e = std::getenv("WINNOW_SYNC_LAUNCHES");
    return e && *e && std::strcmp(e, "0") != 0;
  }();
  return on;
}

#if defined(__CUDACC__)
namespace {
void check(cudaError_t err, const char* what) {
  if (err != cudaSuccess)
    throw std::runtime_error(std::string("CUDA error in ") + what + ": " + cudaGetErrorString(err));
}
}  // namespace

namespace {
// Stream-ordered allocation from the device's default pool, which keeps
// what is freed (release threshold: unlimited) and hands it out again:
// cudaFree synchronises the whole device, and a rebuild or a Thrust call
// that allocates and frees its temporaries would otherwise stall every
// launch queued behind it. Falls back to cudaMalloc where pools are absent.
bool use_pool() {
  static const bool pool = [] {
    int dev = 0, supported = 0;
    if (cudaGetDevice(&dev) != cudaSuccess) return false;
    if (cudaDeviceGetAttribute(&supported, cudaDevAttrMemoryPoolsSupported, dev) != cudaSuccess || !supported)
      return false;
    cudaMemPool_t p;
    if (cudaDeviceGetDefaultMemPool(&p, dev) != cudaSuccess) return false;
    std::uint64_t keep = ~std::uint64_t(0);
    return cudaMemPoolSetAttribute(p, cudaMemPoolAttrReleaseThreshold, &keep) == cudaSuccess;
  }();
  return pool;
}
}  // namespace

void* device_allocate(std::size_t bytes) {
  void* p = nullptr;
  if (bytes == 0) return nullptr;
  if (use_pool())
    check(cudaMallocAsync(&p, bytes, 0), "cudaMallocAsync");
  else
    check(cudaMalloc(&p, bytes), "cudaMalloc");
  count_allocation(bytes);
  return p;
}
void device_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  count_release(p, bytes);
  if (use_pool())
    cudaFreeAsync(p, 0);
  else
    cudaFree(p);
}
void copy_host_to_device(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.to_device_bytes, counters.to_device_calls, n);
  check(cudaMemcpy(d, s, n, cudaMemcpyHostToDevice), "copy to device");
}
void copy_device_to_host(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.to_host_bytes, counters.to_host_calls, n);
  check(cudaMemcpy(d, s, n, cudaMemcpyDeviceToHost), "copy to host");
}
void copy_device_to_device(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.device_copy_bytes, counters.device_copy_calls, n);
  check(cudaMemcpy(d, s, n, cudaMemcpyDeviceToDevice), "device copy");
}
void device_fill_zero(void* d, std::size_t n) {
  if (n) check(cudaMemset(d, 0, n), "cudaMemset");
}
void device_synchronize(const char* where) {
  check(cudaGetLastError(), where);
  check(cudaDeviceSynchronize(), where);
}
const char* backend_name() { return "cuda"; }
const char* gpu_sharing_problem() {
  int dev = 0, mode = cudaComputeModeDefault;
  if (cudaGetDevice(&dev) != cudaSuccess || cudaDeviceGetAttribute(&mode, cudaDevAttrComputeMode, dev) != cudaSuccess)
    return "";
  if (mode == cudaComputeModeExclusiveProcess)
    return "the GPU is in exclusive-process compute mode, so only one process may use it; unless an MPS daemon "
           "shares it, the DEM server will be refused the GPU the CFD solver already holds. Set the default mode "
           "(nvidia-smi -c DEFAULT), start MPS (nvidia-cuda-mps-control -d), or run `winnow dem serve` on its own";
  if (mode == cudaComputeModeProhibited) return "the GPU's compute mode is 'prohibited': no process may use it";
  return "";
}
bool in_device_arena(const void*) { return false; }
const char* device_check_mechanism() { return "none"; }
int backend_parallelism() {
  int dev = 0, sms = 0;
  check(cudaGetDevice(&dev), "cudaGetDevice");
  check(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, dev), "device attribute");
  return sms;
}
#else
#if defined(WINNOW_DEVICE_CHECK)
void* device_allocate(std::size_t bytes) {
  if (bytes == 0) return nullptr;
  void* p = device_arena::allocate(bytes);
  count_allocation(bytes);
  return p;
}
void device_free(void* p, std::size_t bytes) noexcept {
  count_release(p, bytes);
  device_arena::release(p);
}
void open_device_access() { device_arena::open_thread(); }
void close_device_access() noexcept { device_arena::close_thread(); }
void open_device_access_all() { device_arena::open_all(); }
void close_device_access_all() noexcept { device_arena::close_all(); }
bool in_device_arena(const void* p) { return device_arena::contains(p); }
const char* device_check_mechanism() { return device_arena::mechanism(); }
#else
void* device_allocate(std::size_t bytes) {
  if (bytes == 0) return nullptr;
  const std::size_t rounded = (bytes + 63) / 64 * 64;
  void* p = std::aligned_alloc(64, rounded);
  if (!p) throw std::bad_alloc();
  count_allocation(bytes);
  return p;
}
void device_free(void* p, std::size_t bytes) noexcept {
  count_release(p, bytes);
  std::free(p);
}
bool in_device_arena(const void*) { return false; }
const char* device_check_mechanism() { return "none"; }
#endif
void copy_host_to_device(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.to_device_bytes, counters.to_device_calls, n);
  DeviceAccess open;
  std::memcpy(d, s, n);
}
void copy_device_to_host(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.to_host_bytes, counters.to_host_calls, n);
  DeviceAccess open;
  std::memcpy(d, s, n);
}
void copy_device_to_device(void* d, const void* s, std::size_t n) {
  if (!n) return;
  count(counters.device_copy_bytes, counters.device_copy_calls, n);
  DeviceAccess open;
  std::memmove(d, s, n);
}
void device_fill_zero(void* d, std::size_t n) {
  if (!n) return;
  DeviceAccess open;
  std::memset(d, 0, n);
}
void device_synchronize(const char*) {}
const char* backend_name() { return kDeviceCheck ? "openmp-device-check" : "openmp"; }
const char* gpu_sharing_problem() { return ""; }
int backend_parallelism() { return omp_get_max_threads(); }
#endif

}  // namespace winnow
