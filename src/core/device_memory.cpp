#include "core/device_memory.hpp"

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

namespace winnow {

#if defined(__CUDACC__)
namespace {
void check(cudaError_t err, const char* what) {
  if (err != cudaSuccess)
    throw std::runtime_error(std::string("CUDA error in ") + what + ": " + cudaGetErrorString(err));
}
}  // namespace

void* device_allocate(std::size_t bytes) {
  void* p = nullptr;
  if (bytes == 0) return nullptr;
  check(cudaMalloc(&p, bytes), "cudaMalloc");
  return p;
}
void device_free(void* p) noexcept { if (p) cudaFree(p); }
void copy_host_to_device(void* d, const void* s, std::size_t n) {
  if (n) check(cudaMemcpy(d, s, n, cudaMemcpyHostToDevice), "copy to device");
}
void copy_device_to_host(void* d, const void* s, std::size_t n) {
  if (n) check(cudaMemcpy(d, s, n, cudaMemcpyDeviceToHost), "copy to host");
}
void copy_device_to_device(void* d, const void* s, std::size_t n) {
  if (n) check(cudaMemcpy(d, s, n, cudaMemcpyDeviceToDevice), "device copy");
}
void device_fill_zero(void* d, std::size_t n) {
  if (n) check(cudaMemset(d, 0, n), "cudaMemset");
}
void device_synchronize(const char* where) {
  check(cudaGetLastError(), where);
  check(cudaDeviceSynchronize(), where);
}
const char* backend_name() { return "cuda"; }
int backend_parallelism() {
  int dev = 0, sms = 0;
  check(cudaGetDevice(&dev), "cudaGetDevice");
  check(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, dev), "device attribute");
  return sms;
}
#else
void* device_allocate(std::size_t bytes) {
  if (bytes == 0) return nullptr;
  const std::size_t rounded = (bytes + 63) / 64 * 64;
  void* p = std::aligned_alloc(64, rounded);
  if (!p) throw std::bad_alloc();
  return p;
}
void device_free(void* p) noexcept { std::free(p); }
void copy_host_to_device(void* d, const void* s, std::size_t n) { if (n) std::memcpy(d, s, n); }
void copy_device_to_host(void* d, const void* s, std::size_t n) { if (n) std::memcpy(d, s, n); }
void copy_device_to_device(void* d, const void* s, std::size_t n) { if (n) std::memmove(d, s, n); }
void device_fill_zero(void* d, std::size_t n) { if (n) std::memset(d, 0, n); }
void device_synchronize(const char*) {}
const char* backend_name() { return "openmp"; }
int backend_parallelism() { return omp_get_max_threads(); }
#endif

}  // namespace winnow
