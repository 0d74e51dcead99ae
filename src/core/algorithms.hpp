#pragma once
// Sort, scan, search and reduce through CCCL Thrust: CUB-backed on the GPU,
// the OpenMP back end on the CPU. Pointers are raw kernel-memory pointers.
// Every CCCL call of Winnow's goes through here: each holds the device-check
// build's access window open (core/device_memory.hpp) and counts the result
// a reduction hands back to the host as a transfer, on both back ends.
// A CUDA build compiles kernel files with nvcc. Were this header pulled into a
// host-only file of such a build, its loops would run on the host against
// device pointers, so that combination is refused at compile time.
#if defined(WINNOW_CUDA_BUILD) && !defined(__CUDACC__)
#error "kernel header included from a file not compiled by nvcc: list it in winnow_kernel_sources()"
#endif
#include <cstddef>
#include <cstdint>
#include <vector>
#include <thrust/binary_search.h>
#include <thrust/reduce.h>
#include <thrust/scan.h>
#include <thrust/sort.h>
#include <thrust/transform_reduce.h>
#include <thrust/iterator/counting_iterator.h>

#include "core/device_memory.hpp"
#include "core/hd.hpp"

#if defined(__CUDACC__)
#include <thrust/system/cuda/execution_policy.h>
namespace winnow {
// Thrust's temporary storage from core/device_memory's pool (no cudaFree,
// which would synchronise the device, after every sort, scan or reduce).
struct ThrustTemporaries {
  using value_type = char;
  char* allocate(std::ptrdiff_t n) { return static_cast<char*>(device_allocate(std::size_t(n))); }
  void deallocate(char* p, std::size_t n) noexcept { device_free(p, n); }
};
inline ThrustTemporaries& thrust_temporaries() {
  static ThrustTemporaries a;
  return a;
}
}  // namespace winnow
#define WINNOW_THRUST_POLICY thrust::cuda::par(winnow::thrust_temporaries())
#else
#include <thrust/system/omp/execution_policy.h>
#define WINNOW_THRUST_POLICY thrust::omp::par
#endif

namespace winnow {

// Stable: equal keys keep their input order, so the permutation is unique
// (integer keys use CUB's radix sort on the GPU).
template <class K, class V>
void stable_sort_by_key(K* keys, V* values, std::size_t n) {
  DeviceAccessAll open;
  thrust::stable_sort_by_key(WINNOW_THRUST_POLICY, keys, keys + n, values);
}

// out[i] = sum of in[0..i); returns the total. Integer scans are exact.
template <class T>
T exclusive_scan(const T* in, T* out, std::size_t n) {
  if (n == 0) return T(0);
  DeviceAccessAll open;
  thrust::exclusive_scan(WINNOW_THRUST_POLICY, in, in + n, out);
  T last_in, last_out;
  copy_device_to_host(&last_in, in + n - 1, sizeof(T));
  copy_device_to_host(&last_out, out + n - 1, sizeof(T));
  return last_in + last_out;
}

// Reduce op(f(i)) over i in [0, n) starting from init.
// On the GPU, CUB's reduce. On the CPU a fixed partition into chunks of
// kReduceChunk indices, each reduced in index order, the chunks combined in
// order on the calling thread: the partition depends on n alone, so a sum is
// the same bits on any thread count and any machine, and a range of one
// chunk or less -- a small system's every reduction -- runs on the calling
// thread without waking the team. (Thrust's OpenMP reduce, used before, asked
// omp_get_num_procs() at every call and started a full team for any n: on a
// loaded machine each such hand-off waits for a thread that lost its core,
// docs/performance.md 2026-12-24.)
constexpr std::size_t kReduceChunk = 4096;

template <class T, class F, class Op>
T transform_reduce_index(std::size_t n, F f, T init, Op op) {
  DeviceAccessAll open;
  count_implicit_to_host(sizeof(T));
#if defined(__CUDACC__)
  return thrust::transform_reduce(WINNOW_THRUST_POLICY, thrust::counting_iterator<std::size_t>(0),
                                  thrust::counting_iterator<std::size_t>(n), f, init, op);
#else
  const auto reduce_range = [&](std::size_t first, std::size_t last, T acc) {
    for (std::size_t i = first; i < last; ++i) acc = op(acc, f(i));
    return acc;
  };
  if (n <= kReduceChunk) return reduce_range(0, n, init);
  const std::int64_t chunks = std::int64_t((n + kReduceChunk - 1) / kReduceChunk);
  std::vector<T> partial(std::size_t(chunks), init);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t c = 0; c < chunks; ++c) {
    const std::size_t first = std::size_t(c) * kReduceChunk;
    const std::size_t last = first + kReduceChunk < n ? first + kReduceChunk : n;
    partial[std::size_t(c)] = reduce_range(first + 1, last, f(first));
  }
  T acc = init;
  for (const T& part : partial) acc = op(acc, part);
  return acc;
#endif
}

// out[v] = the first index k in the sorted keys[0..n) with keys[k] >= v, for
// v = 0 .. values - 1: the row starts of a CSR structure from sorted row keys.
template <class K, class I>
void lower_bound_of_each(const K* keys, std::size_t n, int values, I* out) {
  DeviceAccessAll open;
  thrust::lower_bound(WINNOW_THRUST_POLICY, keys, keys + n, thrust::counting_iterator<int>(0),
                      thrust::counting_iterator<int>(values), out);
}

struct MaxOp {
  template <class T>
  WINNOW_HD T operator()(T a, T b) const { return a < b ? b : a; }
};
struct MinOp {
  template <class T>
  WINNOW_HD T operator()(T a, T b) const { return b < a ? b : a; }
};
struct SumOp {
  template <class T>
  WINNOW_HD T operator()(T a, T b) const { return a + b; }
};

}  // namespace winnow
