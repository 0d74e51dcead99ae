#pragma once
// A flag in device memory that any number of kernel threads may raise in
// one launch and the host reads with one 4-byte copy: "did any index meet a
// condition", without a reduction (which would allocate temporary storage
// and synchronise on every call on the GPU). Every writer stores the same
// value, so the result is the same on any thread count; the store is
// relaxed-atomic on the CPU (no data race) and a plain store on the GPU.
#include "core/device_array.hpp"
#include "core/hd.hpp"

namespace winnow {

WINNOW_HD_INLINE void raise_flag(int* flag) {
#if defined(__CUDA_ARCH__)
  *reinterpret_cast<volatile int*>(flag) = 1;
#else
  __atomic_store_n(flag, 1, __ATOMIC_RELAXED);
#endif
}

class DeviceFlag {
 public:
  DeviceFlag() : value_(1) { clear(); }
  int* data() { return value_.data(); }
  void clear() { value_.fill_zero(); }
  // One 4-byte copy to the host.
  bool raised() const {
    int v = 0;
    copy_device_to_host(&v, value_.data(), sizeof v);
    return v != 0;
  }

 private:
  DeviceArray<int> value_;
};

}  // namespace winnow
