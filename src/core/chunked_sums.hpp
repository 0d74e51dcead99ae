#pragma once
// Deterministic sums: a fixed partition of the items into chunks, each
// summed in index order into its own slot by one writer (no atomics), the
// host adding the slots in chunk order. The partition depends on the data
// alone, never on the thread count, the machine's core count or the
// process's CPU affinity, so every sum -- hence every Krylov iterate of the
// CFD -- is the same bits on any number of threads and any machine.
//
// (core/algorithms.hpp transform_reduce_index is also the same bits on any
// CPU, but CUB on the GPU adds in another order. Use these where the bits
// must be the GPU's too.)
#include <cstddef>
#include <vector>

#include "core/device_array.hpp"
#include "core/hd.hpp"

namespace winnow {

// `items` in chunks of `items_per_chunk` (the last may be short); a kernel
// gets a chunk number and walks items [first, last).
struct Chunking {
  std::size_t items_per_chunk = 1, items = 0, chunks = 0;
  Chunking(std::size_t item_count, std::size_t per_chunk) {
    items = item_count;
    items_per_chunk = per_chunk > 0 ? per_chunk : 1;
    chunks = (items + items_per_chunk - 1) / items_per_chunk;
  }
  WINNOW_HD std::size_t first(std::size_t c) const { return c * items_per_chunk; }
  WINNOW_HD std::size_t last(std::size_t c) const {
    const std::size_t e = (c + 1) * items_per_chunk;
    return e < items ? e : items;
  }
};

// Up to kMaxSums sums per chunk; the host adds the chunks in order.
class ChunkSums {
 public:
  static constexpr int kMaxSums = 3;
  void prepare(std::size_t chunks) {
    if (slots_.size() != chunks * kMaxSums) slots_.resize(chunks * kMaxSums);
    chunks_ = chunks;
  }
  double* slots() { return slots_.data(); }
  // Sums number s of every chunk, in chunk order.
  void finish(double* out, int count) {
    slots_.copy_to_host(host_);
    for (int s = 0; s < count; ++s) {
      double total = 0.0;
      for (std::size_t c = 0; c < chunks_; ++c) total += host_[c * kMaxSums + s];
      out[s] = total;
    }
  }
  // The largest of sums number 0..count-1 over the chunks (exact: order-free).
  void finish_max(double* out, int count) {
    slots_.copy_to_host(host_);
    for (int s = 0; s < count; ++s) {
      double m = host_.empty() ? 0.0 : host_[s];
      for (std::size_t c = 0; c < chunks_; ++c) m = host_[c * kMaxSums + s] > m ? host_[c * kMaxSums + s] : m;
      out[s] = m;
    }
  }
  // The smallest of sums number s over the chunks, read from the copy the
  // last finish_* made.
  double host_min(int s) const {
    double m = host_.empty() ? 0.0 : host_[s];
    for (std::size_t c = 0; c < chunks_; ++c) m = host_[c * kMaxSums + s] < m ? host_[c * kMaxSums + s] : m;
    return m;
  }

 private:
  DeviceArray<double> slots_;
  std::vector<double> host_;
  std::size_t chunks_ = 0;
};

}  // namespace winnow
