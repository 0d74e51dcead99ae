#pragma once
// The one launch primitive: run f(i) for i in [0, n). Under nvcc it is a CUDA
// kernel with a grid-stride loop; under g++ it is an OpenMP loop handing out
// chunks of 1024 indices on demand (bed bottoms and tops differ in cost).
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

#include "core/hd.hpp"

#if defined(__CUDACC__)
#include <cuda_runtime.h>
#include <stdexcept>
#include <string>
#endif

namespace winnow {

#if defined(__CUDACC__)
template <class F>
__global__ void parallel_for_kernel(std::size_t n, F f) {
  const std::size_t stride = std::size_t(blockDim.x) * gridDim.x;
  for (std::size_t i = std::size_t(blockIdx.x) * blockDim.x + threadIdx.x; i < n; i += stride) f(i);
}

template <class F>
void parallel_for(std::size_t n, F f) {
  if (n == 0) return;
  constexpr unsigned block = 256;
  const std::size_t blocks = (n + block - 1) / block;
  const unsigned grid = blocks > 65535u * 32u ? 65535u * 32u : unsigned(blocks);
  parallel_for_kernel<<<grid, block>>>(n, f);
  const cudaError_t err = cudaGetLastError();
  if (err != cudaSuccess) throw std::runtime_error(std::string("kernel launch: ") + cudaGetErrorString(err));
}
#else
template <class F>
void parallel_for(std::size_t n, F f) {
  const std::int64_t count = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(dynamic, 1024)
  for (std::int64_t i = 0; i < count; ++i) f(static_cast<std::size_t>(i));
}
#endif

}  // namespace winnow
