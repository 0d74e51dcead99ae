// Plane Poiseuille flow (verification 1): gas between no-slip walls at
// y = 0 and y = H, periodic along x and z, driven by a body force rho g_x
// along the periodic axis (the pressure is periodic there, so gravity acts as
// a mean pressure gradient G = rho g_x). The steady profile must match
//   u(y) = G y (H - y) / (2 mu)
// to 1% of its peak, on a uniform grid and on one stretched towards both
// walls (tanh clustering, widths from 0.024 H at the walls to 0.073 H at the
// centre), so every operator's non-uniform spacing is exercised.
#include <gtest/gtest.h>

#include <cmath>

#include <cstdio>

#include "../validation_table.hpp"
#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

constexpr double kH = 1.0, kMu = 0.5, kRho = 1.0, kG = 4.0;  // u_max = G H^2 / (8 mu) = 1

// `profile`, if given, gets (y, u, exact) along one column of cells.
double poiseuille_error(const std::vector<double>& yfaces, double* steady_time = nullptr,
                        validation::ValidationTable* profile = nullptr) {
  Grid grid{{0.0, 0.25, 0.5, 0.75, 1.0}, yfaces, {0.0, 0.1}};
  Boundaries bc = test::all(BoundaryKind::periodic);
  bc[2].kind = bc[3].kind = BoundaryKind::no_slip;
  FluidProperties fluid;
  fluid.density = kRho;
  fluid.viscosity = kMu;
  fluid.gravity = {kG / kRho, 0.0, 0.0};
  SolverSettings settings;
  settings.time_step = 0.05;  // the diffusion time H^2 rho / mu is 2
  FlowSolver s(grid, bc, fluid, settings);
  // The profile is compared only once it has stopped changing.
  const int steps = test::run_to_steady(s, 1e-9, 4000);
  EXPECT_LT(steps, 4000) << "no steady state within 4000 steps";
  if (steady_time) *steady_time = s.time();
  const std::vector<Vec3> u = s.cell_velocity();
  const double u_max = kG * kH * kH / (8.0 * kMu);
  double worst = 0.0;
  for (int j = 0; j < grid.ny(); ++j)
    for (int i = 0; i < grid.nx(); ++i) {
      const double y = grid.centre(i, j, 0).y;
      const double exact = kG * y * (kH - y) / (2.0 * kMu);
      const Vec3 v = u[grid.index(i, j, 0)];
      worst = std::max(worst, std::fabs(v.x - exact) / u_max);
      if (profile && i == 0) profile->add({y, v.x, exact});
      EXPECT_NEAR(v.y, 0.0, 1e-10);
      EXPECT_NEAR(v.z, 0.0, 1e-10);
    }
  return worst;
}

}  // namespace

TEST(CfdPoiseuille, UniformGridWithinOnePercent) {
  double t = 0.0;
  const double err = poiseuille_error(stretched_faces(0.0, kH, 16, 0.0), &t);
  std::printf("Poiseuille, uniform 16 cells: max error %.3e of u_max (steady at t = %.2f)\n", err, t);
  EXPECT_LT(err, 0.01);
}

TEST(CfdPoiseuille, StretchedGridWithinOnePercent) {
  const std::vector<double> y = stretched_faces(0.0, kH, 20, 2.5);
  std::printf("Poiseuille, stretched: wall cell %.4f, centre cell %.4f\n", y[1] - y[0], y[9] - y[8]);
  validation::ValidationTable profile("poiseuille_stretched_profile", {"y", "u", "exact"});
  const double err = poiseuille_error(y, nullptr, &profile);
  std::printf("Poiseuille, stretched 20 cells: max error %.3e of u_max\n", err);
  EXPECT_LT(err, 0.01);
}

// Second order on both grids: each halving of the cells divides the error
// by about 4 (observed order at least 1.8, the scheme's 2 less a margin for
// the coarsest, pre-asymptotic pair).
TEST(CfdPoiseuille, Convergence) {
  double prev_u = 0.0, prev_s = 0.0;
  validation::ValidationTable t("poiseuille_convergence", {"cells", "uniform_error", "stretched_error"});
  for (int n : {8, 16, 32, 64}) {
    const double eu = poiseuille_error(stretched_faces(0.0, kH, n, 0.0));
    const double es = poiseuille_error(stretched_faces(0.0, kH, n, 2.5));
    t.add({double(n), eu, es});
    std::printf("n = %3d: uniform %.3e, stretched %.3e\n", n, eu, es);
    if (n > 8) {
      EXPECT_GT(std::log2(prev_u / eu), 1.8) << "uniform, n = " << n;
      EXPECT_GT(std::log2(prev_s / es), 1.8) << "stretched, n = " << n;
    }
    prev_u = eu;
    prev_s = es;
  }
}
