#pragma once
// The CPU's schedule for the fluid grid's coarse loops (parallel_for_items):
// each of the team's T threads owns one contiguous 1/T of the indices, as a
// static schedule gives it, and takes it in grabs of about an eighth; a
// thread done with its own range goes on to take grabs from the others'.
// On a quiet machine every thread walks only its own range, so the cells a
// thread wrote in one pass are the ones it reads in the next, in its own
// core's cache (a plain dynamic schedule lost that: 15-30 % slower at 48^3
// on the 2-core development machine); when a thread loses its core to
// another process, the other takes over the rest of its range instead of
// waiting for it at the loop's end (the 48^3 cavity beside a busy process:
// 0.70 of the static schedule's time; docs/performance.md, 2026-12-25).
// Which thread runs an index never changes a result: every index writes
// only its own outputs.
// Host-only: the GPU launches every index at once (parallel_for).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>

namespace winnow {

class OwnedRanges {
 public:
  // count indices split into `owners` ranges (owners >= 1).
  OwnedRanges(const OwnedRanges&) = delete;
  OwnedRanges& operator=(const OwnedRanges&) = delete;
  OwnedRanges(std::int64_t count, int owners)
      : owners_(owners),
        heap_(owners > kInlineOwners ? new Cursor[std::size_t(owners)] : nullptr),
        cursors_(heap_ ? heap_.get() : inline_) {
    for (int t = 0; t < owners; ++t) {
      cursors_[t].next.store(count * t / owners, std::memory_order_relaxed);
      cursors_[t].end = count * (t + 1) / owners;
    }
    grab_ = std::max<std::int64_t>(1, count / (8 * std::int64_t(owners)));
  }

  // Thread `me` of the team: its own range first, then the others' in turn.
  template <class F>
  void run(int me, F f) {
    for (int r = 0; r < owners_; ++r) {
      Cursor& c = cursors_[(me + r) % owners_];
      for (;;) {
        const std::int64_t first = c.next.fetch_add(grab_, std::memory_order_relaxed);
        if (first >= c.end) break;
        const std::int64_t last = std::min(first + grab_, c.end);
        for (std::int64_t i = first; i < last; ++i) f(i);
      }
    }
  }

 private:
  // One cache line each: the owners' cursors do not share lines.
  struct alignas(64) Cursor {
    std::atomic<std::int64_t> next{0};
    std::int64_t end = 0;
  };
  // A team of up to kInlineOwners keeps its cursors in the object (on the
  // calling thread's stack): no allocation per loop; a larger one on the heap.
  static constexpr int kInlineOwners = 8;
  int owners_;
  Cursor inline_[kInlineOwners];
  std::unique_ptr<Cursor[]> heap_;
  Cursor* cursors_;
  std::int64_t grab_ = 1;
};

}  // namespace winnow
