#pragma once
// The one launch primitive: run f(i) for i in [0, n). Under nvcc it is a CUDA
// kernel with a grid-stride loop; under g++ it is an OpenMP loop handing out
// chunks of 1024 indices on demand (bed bottoms and tops differ in cost).
// parallel_for_items is the same for coarse items (a CFD x-line, a chunk of
// lines: hundreds to thousands of items of hundreds of cells each), which
// 1024-index chunks would put all on one thread: on the CPU each thread owns
// an equal block and a thread done early takes over the rest of another's
// (core/owned_ranges.hpp); on the GPU it is parallel_for unchanged.
// parallel_for_light is parallel_for for light indices (a cell or a face of
// the fluid grid: a few ns each), and parallel_for_items takes the number of
// cells an item holds: on the CPU a loop of less than kLightParallelMin
// cells of work runs on the calling thread, because waking the team and
// joining it costs more than the split saves (about 20 µs a loop on the
// 2-core development machine: the bubbling bed's 2,560-cell CFD step took
// 17.8 ms on two threads and 7.0 ms on one, docs/performance.md
// 2026-12-22). The GPU launches them all.
// Each index writes only its own outputs, so results do not depend on the
// number of threads or on which thread ran which chunk.
// A CUDA build compiles kernel files with nvcc. Were this header pulled into a
// host-only file of such a build, its loops would run on the host against
// device pointers, so that combination is refused at compile time.
#if defined(WINNOW_CUDA_BUILD) && !defined(__CUDACC__)
#error "kernel header included from a file not compiled by nvcc: list it in winnow_kernel_sources()"
#endif
#include <cstddef>
#include <cstdint>

#include "core/device_memory.hpp"
#include "core/hd.hpp"

#if !defined(__CUDACC__)
#include <omp.h>

#include "core/owned_ranges.hpp"
#endif

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#include <stdexcept>
#include <string>
#endif

namespace winnow {

// Light loops of fewer cells than this run serially on the CPU (above).
constexpr std::size_t kLightParallelMin = 8192;
// The indices a CPU thread takes at a time in parallel_for.
constexpr std::size_t kParallelChunk = 1024;

#if defined(__CUDACC__)
template <class F>
__global__ void parallel_for_kernel(std::size_t n, F f) {
  const std::size_t stride = std::size_t(blockDim.x) * gridDim.x;
  for (std::size_t i = std::size_t(blockIdx.x) * blockDim.x + threadIdx.x; i < n; i += stride) f(i);
}

// A launch that failed, or (WINNOW_SYNC_LAUNCHES=1) a kernel that faulted,
// is reported with the file and line of its parallel_for.
inline void check_launch(cudaError_t err, const char* file, int line) {
  if (err != cudaSuccess)
    throw std::runtime_error(std::string("kernel at ") + file + ":" + std::to_string(line) + ": " +
                             cudaGetErrorString(err));
}

template <class F>
void parallel_for(std::size_t n, F f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  if (n == 0) return;
  constexpr unsigned block = 256;
  const std::size_t blocks = (n + block - 1) / block;
  const unsigned grid = blocks > 65535u * 32u ? 65535u * 32u : unsigned(blocks);
  parallel_for_kernel<<<grid, block>>>(n, f);
  check_launch(cudaGetLastError(), file, line);
  if (sync_after_launches()) check_launch(cudaDeviceSynchronize(), file, line);
}

template <class F>
void parallel_for_light(std::size_t n, F f, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  parallel_for(n, f, file, line);
}

template <class F>
void parallel_for_items(std::size_t n, std::size_t /*cells_per_item*/, F f, const char* file = __builtin_FILE(),
                        int line = __builtin_LINE()) {
  parallel_for(n, f, file, line);
}
#else
template <class F>
void parallel_for(std::size_t n, F f) {
  const std::int64_t count = static_cast<std::int64_t>(n);
  // One chunk or less would go to one thread anyway: run it on this one
  // without waking the team (the same indices, the same results).
#pragma omp parallel if (n > kParallelChunk)
  {
    DeviceAccess open;  // this thread of the team
#pragma omp for schedule(dynamic, kParallelChunk)
    for (std::int64_t i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
  }
}

template <class F>
void parallel_for_items(std::size_t n, std::size_t cells_per_item, F f) {
  const std::int64_t count = static_cast<std::int64_t>(n);
  const int threads = omp_get_max_threads();
  if (n * cells_per_item < kLightParallelMin || threads == 1) {
    DeviceAccess open;
    for (std::int64_t i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
    return;
  }
  OwnedRanges ranges(count, threads);
#pragma omp parallel
  {
    DeviceAccess open;
    ranges.run(omp_get_thread_num(), [&](std::int64_t i) { f(static_cast<std::size_t>(i)); });
  }
}

template <class F>
void parallel_for_light(std::size_t n, F f) {
  parallel_for_items(n, 1, f);
}
#endif

}  // namespace winnow
