#pragma once
// Host/device qualifiers: the same kernel source is compiled by g++ (OpenMP
// loops on the CPU) and by nvcc (CUDA kernels). See docs/architecture.md.

#if defined(__CUDACC__)
#define WINNOW_HD __host__ __device__
#define WINNOW_HD_INLINE __host__ __device__ __forceinline__
#else
#define WINNOW_HD
#define WINNOW_HD_INLINE inline __attribute__((always_inline))
#endif
