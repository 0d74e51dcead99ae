#pragma once
// Reorder an array by an index permutation: a[k] <- a[order[k]].
#include "core/device_array.hpp"
#include "core/parallel_for.hpp"

namespace winnow {

template <class T>
void permute_in_place(DeviceArray<T>& a, const int* order, DeviceArray<T>& scratch) {
  scratch.resize(a.size());
  const T* src = a.data();
  T* dst = scratch.data();
  parallel_for(a.size(), [=] WINNOW_HD(std::size_t k) { dst[k] = src[order[k]]; });
  a.swap(scratch);
}

template <class T>
void permute_in_place(DeviceArray<T>& a, const int* order) {
  DeviceArray<T> scratch;
  permute_in_place(a, order, scratch);
}

}  // namespace winnow
