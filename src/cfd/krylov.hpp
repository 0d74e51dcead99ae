#pragma once
// Krylov solvers for seven-point systems (cfd/stencil.hpp): conjugate
// gradients for the symmetric pressure equation, BiCGStab for the momentum
// predictor (upwind convection makes it non-symmetric). Every dot product is
// a fixed-partition chunk sum (core/chunked_sums.hpp), so iterates do not depend
// on the thread count.
#include <memory>

#include "cfd/stencil.hpp"
#include "core/chunked_sums.hpp"
#include "core/device_array.hpp"

namespace winnow::cfd {

struct SolveResult {
  int iterations = 0;
  double residual = 0.0;  // |b - A x| / |b| at the end (0 when b = 0)
  bool converged = false;
};

// z = M^-1 r for a symmetric positive definite M.
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  virtual void apply(const double* r, double* z) = 0;
};

// M = diag(A).
class JacobiPreconditioner : public Preconditioner {
 public:
  void setup(const Stencil& a);
  void apply(const double* r, double* z) override;

 private:
  DeviceArray<double> inverse_;
};

// Scratch vectors and reduction slots, kept between solves.
struct KrylovWorkspace {
  DeviceArray<double> r, z, p, q, s, t, y, r0;
  ChunkSums sums;
  void resize(std::size_t n);
};

// Solves A x = b (b = a.rhs()) from the initial guess in x. `singular`: A is
// a pure-Neumann (or periodic) Laplacian whose null space is the constants;
// the residual is then projected onto zero mean (the compatible part of b)
// and x returned with zero mean.
SolveResult solve_cg(const Stencil& a, double* x, Preconditioner& m, double tolerance, int max_iterations,
                     KrylovWorkspace& ws, bool singular);
// Jacobi-preconditioned BiCGStab (van der Vorst 1992) for a non-symmetric A.
SolveResult solve_bicgstab(const Stencil& a, double* x, double tolerance, int max_iterations, KrylovWorkspace& ws);

// Deterministic dot product and mean (used by the solvers and the solver set-up).
double dot(const Box& box, const double* a, const double* b, ChunkSums& sums);
double mean(const Box& box, const double* a, ChunkSums& sums);

}  // namespace winnow::cfd
