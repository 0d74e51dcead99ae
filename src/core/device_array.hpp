#pragma once
// An owning array in kernel memory with explicit host transfers. Kernels get
// its raw pointer; host code reads it only through to_host()/copy_to_host().
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/device_memory.hpp"

namespace winnow {

template <class T>
class DeviceArray {
  static_assert(std::is_trivially_copyable<T>::value, "device arrays hold plain data");

 public:
  DeviceArray() = default;
  explicit DeviceArray(std::size_t n) { resize(n); }
  explicit DeviceArray(const std::vector<T>& host) { assign(host); }
  ~DeviceArray() { device_free(data_, capacity_ * sizeof(T)); }
  DeviceArray(const DeviceArray& o) { *this = o; }
  DeviceArray& operator=(const DeviceArray& o) {
    if (this != &o) {
      resize(o.size_);
      copy_device_to_device(data_, o.data_, bytes());
    }
    return *this;
  }
  DeviceArray(DeviceArray&& o) noexcept { swap(o); }
  DeviceArray& operator=(DeviceArray&& o) noexcept {
    swap(o);
    return *this;
  }
  void swap(DeviceArray& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
  }

  // Contents are unspecified after growing; callers fill what they resize.
  void resize(std::size_t n) {
    if (n > capacity_) {
      device_free(data_, capacity_ * sizeof(T));
      data_ = static_cast<T*>(device_allocate(n * sizeof(T)));
      capacity_ = n;
    }
    size_ = n;
  }
  // Frees the memory (resize only ever grows it).
  void release() {
    device_free(data_, capacity_ * sizeof(T));
    data_ = nullptr;
    size_ = capacity_ = 0;
  }
  void assign(const std::vector<T>& host) {
    resize(host.size());
    copy_host_to_device(data_, host.data(), bytes());
  }
  void fill_zero() { device_fill_zero(data_, bytes()); }
  // Grows by host.size() elements, keeping the current ones. Capacity grows
  // geometrically (at least 1.5 times), so a feed that appends a few
  // spheres every few steps copies only what it adds, not the whole array.
  void append(const std::vector<T>& host) {
    const std::size_t n = size_ + host.size();
    if (n > capacity_) {
      const std::size_t grown = capacity_ + capacity_ / 2;
      reserve(n > grown ? n : grown);
    }
    copy_host_to_device(data_ + size_, host.data(), host.size() * sizeof(T));
    size_ = n;
  }
  // Makes room for n elements, keeping the current ones.
  void reserve(std::size_t n) {
    if (n <= capacity_) return;
    T* grown = static_cast<T*>(device_allocate(n * sizeof(T)));
    copy_device_to_device(grown, data_, bytes());
    device_free(data_, capacity_ * sizeof(T));
    data_ = grown;
    capacity_ = n;
  }
  std::size_t capacity() const { return capacity_; }
  void copy_to_host(std::vector<T>& host) const {
    host.resize(size_);
    copy_device_to_host(host.data(), data_, bytes());
  }
  std::vector<T> to_host() const {
    std::vector<T> h;
    copy_to_host(h);
    return h;
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::size_t bytes() const { return size_ * sizeof(T); }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace winnow
