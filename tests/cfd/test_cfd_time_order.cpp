// Order of accuracy in time (docs/cfd.md "Time stepping"): the error at a
// fixed time falls with dt like dt for backward Euler and dt^2 for BDF2.
//
// 1. Forced shear wave, analytic. A periodic box, at rest at t = 0, driven
//    from then on by the source S_x = f sin(k y). Nothing is convected and
//    div u = 0, so on the grid each x-face obeys the ODE
//      rho du/dt = -mu lambda_h u + f sin(k y_j),
//      lambda_h = (2 - 2 cos(k h)) / h^2   (the discrete Laplacian's eigenvalue),
//    whose solution u = f sin(k y_j) / (mu lambda_h) (1 - exp(-mu lambda_h t / rho))
//    is the exact answer of the space-discrete equations: the error measured
//    is the time error alone.
// 2. Forced vortex with convection, a moving void fraction and the full
//    stress: every explicit part of the step (old fluxes, deferred
//    correction, transpose stress, incremental pressure) and d(eps)/dt in
//    continuity. No closed form, so the error is against a run with dt/32
//    (BDF2) on the same grid.
#include <gtest/gtest.h>

#include <cstdio>

#include "../validation_table.hpp"
#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

constexpr double kPi = 3.14159265358979323846;

double order(double coarse, double fine) { return std::log2(coarse / fine); }

// Test 1: max over faces of |u - exact| / max |exact| at t = T.
double shear_wave_error(TimeScheme scheme, int steps) {
  const int n = 16;
  const Grid grid{{0.0, 0.5, 1.0}, stretched_faces(0.0, 1.0, n, 0.0), {0.0, 0.5}};
  const double k = 2 * kPi, h = 1.0 / n, rho = 1.0, mu = 1.0 / (k * k), f = 1.0;
  const double lambda = (2.0 - 2.0 * std::cos(k * h)) / (h * h), rate = mu * lambda / rho;
  const double T = 1.0 / rate;  // one relaxation time
  FluidProperties fluid;
  fluid.density = rho;
  fluid.viscosity = mu;
  fluid.gravity = {0.0, 0.0, 0.0};
  SolverSettings settings;
  settings.time_step = T / steps;
  settings.time_scheme = scheme;
  settings.momentum_tolerance = 1e-13;
  FlowSolver s(grid, test::all(BoundaryKind::periodic), fluid, settings);
  std::vector<Vec3> src(grid.cells());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2; ++i) src[grid.index(i, j, 0)] = {f * std::sin(k * grid.centre(i, j, 0).y), 0.0, 0.0};
  s.set_particle_momentum(src, std::vector<double>(grid.cells(), 0.0), std::vector<Vec3>(grid.cells()));
  for (int m = 0; m < steps; ++m) s.step();
  const std::vector<double> u = s.face_velocity(0);  // x periodic: 2 faces per row
  const double amplitude = f / (mu * lambda) * (1.0 - std::exp(-rate * s.time()));
  double worst = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < 2; ++i)
      worst = std::max(worst, std::fabs(u[std::size_t(i) + 2 * std::size_t(j)] -
                                        amplitude * std::sin(k * grid.centre(i, j, 0).y)));
  return worst / amplitude;
}

// Test 2: the face velocities at t = T.
std::vector<double> vortex(TimeScheme scheme, int steps) {
  const int n = 16;
  const Grid grid{stretched_faces(0.0, 1.0, n, 0.0), stretched_faces(0.0, 1.0, n, 0.0), {0.0, 0.1}};
  FluidProperties fluid;
  fluid.density = 1.0;
  fluid.viscosity = 0.02;
  fluid.gravity = {0.0, 0.0, 0.0};
  const double T = 0.5, k = 2 * kPi;
  SolverSettings settings;
  settings.time_step = T / steps;
  settings.time_scheme = scheme;
  settings.pressure_tolerance = 1e-12;
  settings.momentum_tolerance = 1e-13;
  FlowSolver s(grid, test::all(BoundaryKind::periodic), fluid, settings);
  std::vector<Vec3> src(grid.cells());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 x = grid.centre(i, j, 0);
      src[grid.index(i, j, 0)] = 2.0 * Vec3{std::sin(k * x.x) * std::cos(k * x.y), -std::cos(k * x.x) * std::sin(k * x.y), 0.0};
    }
  s.set_particle_momentum(src, std::vector<double>(grid.cells(), 0.0), std::vector<Vec3>(grid.cells()));
  // A void-fraction wave moving along x with phase 2 t^2 (d(eps)/dt = 0 at
  // t = 0, where the gas is at rest).
  auto eps = [&](double t) {
    std::vector<double> e(grid.cells());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 x = grid.centre(i, j, 0);
        e[grid.index(i, j, 0)] = 0.75 + 0.15 * std::sin(k * x.x - 2.0 * t * t) * std::cos(k * x.y);
      }
    return e;
  };
  s.set_void_fraction(eps(0.0));
  for (int m = 1; m <= steps; ++m) {
    s.set_void_fraction(eps(m * settings.time_step));
    s.step();
  }
  std::vector<double> u = s.face_velocity(0), v = s.face_velocity(1);
  u.insert(u.end(), v.begin(), v.end());
  return u;
}

double difference(const std::vector<double>& a, const std::vector<double>& ref) {
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::fabs(a[i] - ref[i]));
    scale = std::max(scale, std::fabs(ref[i]));
  }
  return worst / scale;
}

}  // namespace

TEST(CfdTimeOrder, ShearWaveEulerFirstBdf2SecondOrder) {
  double e[2][3];
  for (int s = 0; s < 2; ++s)
    for (int r = 0; r < 3; ++r) e[s][r] = shear_wave_error(s ? TimeScheme::bdf2 : TimeScheme::euler, 10 << r);
  validation::ValidationTable t("shear_wave_time_order", {"steps_per_period", "euler_error", "bdf2_error"});
  for (int r = 0; r < 3; ++r) t.add({double(10 << r), e[0][r], e[1][r]});
  for (int s = 0; s < 2; ++s)
    std::printf("shear wave, %s: error at T with dt = T/10, T/20, T/40: %.3e %.3e %.3e; order %.3f, %.3f\n",
                s ? "bdf2 " : "euler", e[s][0], e[s][1], e[s][2], order(e[s][0], e[s][1]), order(e[s][1], e[s][2]));
  EXPECT_GT(order(e[0][1], e[0][2]), 0.8);
  EXPECT_LT(order(e[0][1], e[0][2]), 1.2);
  EXPECT_GT(order(e[1][1], e[1][2]), 1.8);
  EXPECT_GT(order(e[1][0], e[1][1]), 1.8);
}

TEST(CfdTimeOrder, ConvectedVortexWithMovingVoidFraction) {
  const std::vector<double> ref = vortex(TimeScheme::bdf2, 8 * 32);
  double e[2][3];
  for (int s = 0; s < 2; ++s)
    for (int r = 0; r < 3; ++r) e[s][r] = difference(vortex(s ? TimeScheme::bdf2 : TimeScheme::euler, 8 << r), ref);
  for (int s = 0; s < 2; ++s)
    std::printf("vortex, %s: error at T with dt = T/8, T/16, T/32: %.3e %.3e %.3e; order %.3f, %.3f\n",
                s ? "bdf2 " : "euler", e[s][0], e[s][1], e[s][2], order(e[s][0], e[s][1]), order(e[s][1], e[s][2]));
  EXPECT_GT(order(e[0][1], e[0][2]), 0.8);
  EXPECT_LT(order(e[0][1], e[0][2]), 1.2);
  EXPECT_GT(order(e[1][1], e[1][2]), 1.8);
}
