#pragma once
// Raw allocation and copies in the memory space where kernels run: GPU memory
// in a CUDA build, ordinary (64-byte aligned) host memory otherwise. Host-only
// code uses these through DeviceArray and never dereferences device memory.
#include <cstddef>

namespace winnow {

void* device_allocate(std::size_t bytes);
void device_free(void* p) noexcept;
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

}  // namespace winnow
