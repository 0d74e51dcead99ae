// Thread-count independence (verification 5): the same run on 1 and on 2
// OpenMP threads gives bit-identical fields. The run uses every part of a
// step: stretched axes, a periodic axis, walls, an inlet and an outlet,
// changing eps, implicit drag, the full (transpose and bulk) stress, the
// multigrid-preconditioned pressure CG, and enough cells (4608) that
// parallel_for's chunks of 1024 spread over threads; once more with BDF2, a
// distributor inlet and a change of time step.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

struct Fields {
  std::vector<Vec3> u, grad_p;
  std::vector<Mat3> grad_u;
  // The same three from coupling_fields (what a coupled step sends), its
  // vectors reused from an earlier call.
  std::vector<Vec3> sent_u, sent_grad_p;
  std::vector<Mat3> sent_grad_u;
  std::vector<double> p;
  std::vector<int> iterations;
};

Fields run(int threads, bool multigrid, bool bdf2_distributor) {
  omp_set_num_threads(threads);
  Grid grid{stretched_faces(0.0, 0.03, 16, 1.0), {0.0, 0.002, 0.004, 0.006, 0.008, 0.01, 0.012, 0.015, 0.02, 0.025, 0.03, 0.036, 0.042},
            stretched_faces(0.0, 0.08, 24, 1.5)};
  Boundaries bc = test::all(BoundaryKind::no_slip);
  bc[2].kind = bc[3].kind = BoundaryKind::periodic;
  bc[4].kind = BoundaryKind::velocity_inlet;
  bc[4].velocity = {0.01, 0.0, 0.2};
  if (bdf2_distributor) bc[4].openings = {{0.003, 0.004, 0.0117, 0.0093}, {0.015, 0.0, 0.03, 0.0065}, {0.0, 0.03, 0.02, 0.033}};
  bc[5].kind = BoundaryKind::pressure_outlet;
  SolverSettings settings;
  settings.time_step = 5e-4;
  settings.multigrid = multigrid;
  if (bdf2_distributor) settings.time_scheme = TimeScheme::bdf2;
  FlowSolver s(grid, bc, FluidProperties{}, settings);
  const std::size_t n = grid.cells();
  std::vector<double> eps(n), beta(n);
  std::vector<Vec3> src(n), ustar(n);
  Fields f;
  f.sent_u.assign(7, Vec3{1, 2, 3});  // a wrong size and stale values: coupling_fields must replace them
  for (int step = 0; step < 8; ++step) {
    s.coupling_fields(f.sent_u, f.sent_grad_u, f.sent_grad_p);
    if (bdf2_distributor && step == 5) s.set_time_step(3e-4);  // variable-step BDF2
    const std::vector<Vec3> u = s.cell_velocity();
    for (int k = 0; k < grid.nz(); ++k)
      for (int j = 0; j < grid.ny(); ++j)
        for (int i = 0; i < grid.nx(); ++i) {
          const std::size_t c = grid.index(i, j, k);
          const Vec3 x = grid.centre(i, j, k);
          eps[c] = 0.6 + 0.4 * std::sin(100 * x.x + 70 * x.z - 0.3 * step) * std::sin(100 * x.x + 70 * x.z - 0.3 * step);
          beta[c] = 2e3 * (1.0 - eps[c]);
          ustar[c] = u[c];
          src[c] = -beta[c] * u[c] + Vec3{0.1, 0.0, 0.5};
        }
    s.set_void_fraction(eps);
    s.set_particle_momentum(src, beta, ustar);
    const StepStats st = s.step();
    f.iterations.push_back(st.pressure_iterations);
    f.iterations.push_back(st.momentum_iterations);
  }
  f.u = s.cell_velocity();
  f.grad_u = s.velocity_gradient();
  f.grad_p = s.pressure_gradient();
  f.p = s.pressure();
  s.coupling_fields(f.sent_u, f.sent_grad_u, f.sent_grad_p);
  return f;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(CfdThreads, OneAndTwoThreadsGiveIdenticalBits) {
  const int before = omp_get_max_threads();
  for (int variant = 0; variant < 3; ++variant) {
    const bool multigrid = variant != 1, bdf2 = variant == 2;
    const Fields one = run(1, multigrid, bdf2), two = run(2, multigrid, bdf2);
    EXPECT_TRUE(same_bits(one.u, two.u)) << "variant " << variant;
    EXPECT_TRUE(same_bits(one.grad_u, two.grad_u));
    EXPECT_TRUE(same_bits(one.grad_p, two.grad_p));
    EXPECT_TRUE(same_bits(one.p, two.p));
    EXPECT_EQ(one.iterations, two.iterations);
    // A consistency test: the fields sent are the getters' to the bit.
    EXPECT_TRUE(same_bits(one.sent_u, one.u));
    EXPECT_TRUE(same_bits(one.sent_grad_u, one.grad_u));
    EXPECT_TRUE(same_bits(one.sent_grad_p, one.grad_p));
    EXPECT_GT(test::max_speed(one.u), 0.0);
  }
  omp_set_num_threads(before);
}
