// The full viscous stress of the volume-averaged gas (docs/cfd.md "Viscous
// term"): tau = eps mu (grad u + grad u^T - 2/3 (div u) I).
//
// 1. Manufactured solution, steady, with variable eps (so div u != 0 and the
//    transpose and bulk parts matter): periodic in x, walls at y = 0, 1,
//      eps u = curl psi,  psi = A sin^2(pi y) (1/2 + cos 2 pi x),
//      eps = 0.7 + 0.2 cos(2 pi x + 0.3) sin(pi y),  p = 0,
//    driven by the source S = rho eps (u.grad) u - div tau that makes it an
//    exact steady solution (derivatives by central differences of the
//    closed forms, step 1e-4: error ~1e-8). The solver must converge to it
//    at second order in h; with the Laplacian stress alone (the same source)
//    it converges to something else.
// 2. With uniform eps the extra terms are mu grad(div u), zero where the
//    continuity equation holds: the discrete form is that exactly (its
//    edge terms telescope into the cell divergences), so the lid-driven
//    cavity is the same with either stress to the pressure tolerance.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "../validation_table.hpp"
#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

constexpr double kPi = 3.14159265358979323846, kA = 0.2, kRho = 1.0, kMu = 0.1;

double eps_at(double x, double y) { return 0.7 + 0.2 * std::cos(2 * kPi * x + 0.3) * std::sin(kPi * y); }

std::array<double, 2> u_at(double x, double y) {
  const double s = std::sin(kPi * y), e = eps_at(x, y);
  return {kA * kPi * std::sin(2 * kPi * y) * (0.5 + std::cos(2 * kPi * x)) / e,
          kA * s * s * 2 * kPi * std::sin(2 * kPi * x) / e};
}

constexpr double kDelta = 1e-4;

// d u_i / d x_j by central differences.
double du(int i, int j, double x, double y) {
  const double dx = j == 0 ? kDelta : 0.0, dy = j == 1 ? kDelta : 0.0;
  return (u_at(x + dx, y + dy)[i] - u_at(x - dx, y - dy)[i]) / (2 * kDelta);
}

double tau(int i, int j, double x, double y) {
  const double div = du(0, 0, x, y) + du(1, 1, x, y);
  return eps_at(x, y) * kMu * (du(i, j, x, y) + du(j, i, x, y) - (i == j ? 2.0 / 3.0 * div : 0.0));
}

// S_i = rho eps (u.grad) u_i - sum_j d tau_ij / d x_j.
double source(int i, double x, double y) {
  const std::array<double, 2> u = u_at(x, y);
  double s = kRho * eps_at(x, y) * (u[0] * du(i, 0, x, y) + u[1] * du(i, 1, x, y));
  s -= (tau(i, 0, x + kDelta, y) - tau(i, 0, x - kDelta, y)) / (2 * kDelta);
  s -= (tau(i, 1, x, y + kDelta) - tau(i, 1, x, y - kDelta)) / (2 * kDelta);
  return s;
}

// Max over faces of |u - u_exact| / max |u_exact|.
double manufactured_error(int n, ViscousStress stress) {
  const Grid grid{stretched_faces(0.0, 1.0, n, 0.0), stretched_faces(0.0, 1.0, n, 0.0), {0.0, 0.1}};
  Boundaries bc = test::all(BoundaryKind::periodic);
  bc[2].kind = bc[3].kind = BoundaryKind::no_slip;
  FluidProperties fluid;
  fluid.density = kRho;
  fluid.viscosity = kMu;
  fluid.gravity = {0.0, 0.0, 0.0};
  SolverSettings settings;
  settings.time_step = 0.05;
  settings.viscous_stress = stress;
  settings.pressure_tolerance = 1e-12;
  FlowSolver s(grid, bc, fluid, settings);
  std::vector<double> eps(grid.cells());
  std::vector<Vec3> src(grid.cells());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec3 c = grid.centre(i, j, 0);
      eps[grid.index(i, j, 0)] = eps_at(c.x, c.y);
      src[grid.index(i, j, 0)] = {source(0, c.x, c.y), source(1, c.x, c.y), 0.0};
    }
  s.set_void_fraction(eps);
  s.set_particle_momentum(src, std::vector<double>(grid.cells(), 0.0), std::vector<Vec3>(grid.cells()));
  const int steps = test::run_to_steady(s, 1e-9, 20000);
  std::printf("  %d^2, %s stress: steady after %d steps\n", n, stress == ViscousStress::deviatoric ? "full" : "Laplacian", steps);
  const std::vector<double> u = s.face_velocity(0), v = s.face_velocity(1);
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {  // x-faces (x periodic: n per row), y-faces (n + 1 per column)
      const double xf = grid.x[i], yc = grid.centre(i, j, 0).y, xc = grid.centre(i, j, 0).x, yf = grid.y[j];
      const double ue = u_at(xf, yc)[0], ve = u_at(xc, yf)[1];
      worst = std::max({worst, std::fabs(u[std::size_t(i) + std::size_t(n) * j] - ue),
                        std::fabs(v[std::size_t(i) + std::size_t(n) * j] - ve)});
      scale = std::max({scale, std::fabs(ue), std::fabs(ve)});
    }
  return worst / scale;
}

}  // namespace

TEST(CfdStress, ManufacturedVariableVoidFractionSecondOrder) {
  const double e16 = manufactured_error(16, ViscousStress::deviatoric);
  const double e32 = manufactured_error(32, ViscousStress::deviatoric);
  const double l32 = manufactured_error(32, ViscousStress::laplacian);
  validation::ValidationTable t("manufactured_stress", {"cells", "error_full_stress"});
  t.add({16.0, e16});
  t.add({32.0, e32});
  std::printf("manufactured, full stress: error %.3e (16^2), %.3e (32^2), order %.2f; Laplacian stress only: %.3e (32^2)\n",
              e16, e32, std::log2(e16 / e32), l32);
  EXPECT_LT(e32, 0.01);
  EXPECT_GT(std::log2(e16 / e32), 1.8);
  EXPECT_GT(l32, 10.0 * e32);
}

TEST(CfdStress, UniformVoidFractionLeavesTheFlowUnchanged) {
  std::vector<double> u[2];
  for (int m = 0; m < 2; ++m) {
    const Grid grid{stretched_faces(0.0, 1.0, 16, 1.0), stretched_faces(0.0, 1.0, 16, 1.0), {0.0, 0.1}};
    Boundaries bc;
    bc[3].velocity = {1.0, 0.0, 0.0};
    bc[4].kind = bc[5].kind = BoundaryKind::periodic;
    FluidProperties fluid;
    fluid.density = 1.0;
    fluid.viscosity = 0.01;
    fluid.gravity = {0.0, 0.0, 0.0};
    SolverSettings settings;
    settings.time_step = 1.0 / 16;
    settings.pressure_tolerance = 1e-12;
    settings.viscous_stress = m ? ViscousStress::laplacian : ViscousStress::deviatoric;
    FlowSolver s(grid, bc, fluid, settings);
    s.set_void_fraction(std::vector<double>(grid.cells(), 0.6));
    for (int n = 0; n < 50; ++n) s.step();
    u[m] = s.face_velocity(0);
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < u[0].size(); ++i) worst = std::max(worst, std::fabs(u[0][i] - u[1][i]));
  std::printf("cavity, eps = 0.6: full and Laplacian stress differ by %.2e of the lid speed\n", worst);
  EXPECT_LT(worst, 1e-9);
}
