#pragma once
// A seven-point linear system on a structured box of unknowns, stored by
// coefficient arrays in kernel memory (no kernel code here):
//
//   diag_P x_P - sum_{k<6} off_k,P x_{nb_k(P)} = b_P,
//
// neighbours k = 0..5 at -x, +x, -y, +y, -z, +z, wrapping round on periodic
// axes. off_k is 0 where a row has no neighbour k (a non-periodic end), so a
// kernel may then read any valid entry, e.g. x_P itself.
//
// A symmetric system (the pressure equation) stores only the + couplings
// off_1, off_3, off_5: the - coupling of a row is the + coupling of its -
// neighbour. Four arrays instead of seven to stream through per sweep.
#include <cstddef>

#include "core/chunked_sums.hpp"
#include "core/device_array.hpp"
#include "core/hd.hpp"

namespace winnow::cfd {

// Box of unknowns: index = i + m0 (j + m1 k). Kernels take it by value.
struct Box {
  int m[3] = {0, 0, 0};
  int periodic[3] = {0, 0, 0};
  WINNOW_HD std::size_t size() const { return std::size_t(m[0]) * std::size_t(m[1]) * std::size_t(m[2]); }
  WINNOW_HD std::size_t lines() const { return std::size_t(m[1]) * std::size_t(m[2]); }
  WINNOW_HD std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(m[0]) * (std::size_t(j) + std::size_t(m[1]) * std::size_t(k));
  }
};

// The CFD's deterministic sums (core/chunked_sums.hpp) walk whole x-lines:
// a box's lines in chunks of about kChunkCells cells.
constexpr std::size_t kChunkCells = 512;
inline Chunking line_chunks(const Box& box) {
  return Chunking(box.lines(), box.m[0] > 0 ? kChunkCells / std::size_t(box.m[0]) : 1);
}

// Kernel-side view: raw pointers, copied into kernels by value.
struct StencilView {
  Box box;
  int symmetric;
  const double* diag;
  const double* off[6];  // symmetric: only off[1], off[3], off[5]
};

class Stencil {
 public:
  void resize(const Box& box, bool symmetric = false) {
    box_ = box;
    symmetric_ = symmetric;
    diag_.resize(box.size());
    b_.resize(box.size());
    for (int k = 0; k < 6; ++k) off_[k].resize(symmetric && k % 2 == 0 ? 0 : box.size());
  }
  bool symmetric() const { return symmetric_; }
  const Box& box() const { return box_; }
  std::size_t size() const { return box_.size(); }
  double* diag() { return diag_.data(); }
  double* off(int k) { return off_[k].data(); }
  double* rhs() { return b_.data(); }
  const double* rhs() const { return b_.data(); }
  StencilView view() const {
    StencilView v{box_, symmetric_ ? 1 : 0, diag_.data(), {}};
    for (int k = 0; k < 6; ++k) v.off[k] = symmetric_ && k % 2 == 0 ? nullptr : off_[k].data();
    return v;
  }
  // Host copies, for tests and the multigrid set-up.
  const DeviceArray<double>& diag_array() const { return diag_; }
  const DeviceArray<double>& off_array(int k) const { return off_[k]; }

 private:
  Box box_;
  bool symmetric_ = false;
  DeviceArray<double> diag_, b_;
  DeviceArray<double> off_[6];
};

}  // namespace winnow::cfd
