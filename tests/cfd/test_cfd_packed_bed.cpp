// A fixed packed bed (verification 3): eps = 0.451335 in the middle third of
// a column, 1 elsewhere; gas (rho 10, mu 1.5e-3) enters the bottom at a
// superficial U through a velocity inlet and leaves the top through a
// pressure outlet; free-slip side walls. The particles are at rest, so the
// DEM side would send beta = Gidaspow's Ergun branch (src/coupling/
// drag_law.hpp gidaspow_beta, d = 1 mm) at the cell's slip |u|, u* = the
// velocity sent and source = -beta u*, i.e. S(u) = -beta u. beta's slip is
// lagged one step (taken from the velocity sent) and the run goes to steady
// state, where lag and u* = u vanish. The steady bed pressure drop, the
// pressure difference across the bed less the hydrostatic rho g dz, must
// equal Ergun (1952),
//   dP = L [150 (1-eps)^2 mu U / (eps^3 d^2) + 1.75 (1-eps) rho U^2 / (eps^3 d)],
// within 0.1 % for U = 0.002, 0.005, 0.01, 0.02 m/s (docs/verification-
// references.md lists 23.0 / 57.5 / 115.1 / 230.5 Pa for L = 15.6 mm).
//
// Why 0.1 %: the run goes to a steady state converged to 1e-12, the bed is
// exactly 12 cells long and the drag is Ergun's own, so what is left is
// physics Ergun leaves out — the viscous stress where the interstitial
// speed jumps from U to U/eps within one cell at the bed's two faces, of
// order 2 mu U (1/eps - 1) / h against Ergun's viscous term: 2.4e-4 of it
// at these cells, independent of U while viscous drag dominates and less as
// the inertial term grows. Measured 2.2e-4 (U = 0.002) falling to 1.5e-4
// (0.02), as that says. 1e-3 is four times the estimate; an error of 0.1 %
// in the drag, the void-fraction weighting of the pressure gradient or the
// hydrostatic correction shows (the former 5 % let 25 times that through).
#include <gtest/gtest.h>

#include <cstdio>

#include "cfd_test_support.hpp"
#include "coupling/drag_law.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

constexpr double kEps = 0.451335, kD = 1e-3, kRho = 10.0, kMu = 1.5e-3, kL = 0.0156, kG = 9.81;

double ergun(double u) {
  const double e3 = kEps * kEps * kEps;
  return kL * (150.0 * (1 - kEps) * (1 - kEps) * kMu * u / (e3 * kD * kD) + 1.75 * (1 - kEps) * kRho * u * u / (e3 * kD));
}

struct BedResult {
  double dp = 0.0;
  int steps = 0;
  double mass_imbalance = 0.0;
};

BedResult run_bed(double superficial, int nz) {
  const Grid grid = Grid::uniform({0, 0, 0}, {0.004, 0.004, 3 * kL}, 2, 2, nz);
  Boundaries bc = test::all(BoundaryKind::free_slip);
  bc[4].kind = BoundaryKind::velocity_inlet;
  bc[4].velocity = {0, 0, superficial};
  bc[5].kind = BoundaryKind::pressure_outlet;
  bc[5].pressure = 1000.0;
  FluidProperties fluid;
  fluid.density = kRho;
  fluid.viscosity = kMu;
  fluid.gravity = {0, 0, -kG};
  SolverSettings settings;
  settings.time_step = 2e-3;
  FlowSolver s(grid, bc, fluid, settings);
  const std::size_t n = grid.cells();
  std::vector<double> eps(n, 1.0), beta(n, 0.0);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < grid.ny(); ++j)
      for (int i = 0; i < grid.nx(); ++i) {
        const double z = grid.centre(i, j, k).z;
        if (z > kL && z < 2 * kL) eps[grid.index(i, j, k)] = kEps;
      }
  s.set_void_fraction(eps);
  const DragLaw law;  // Gidaspow, Ergun below eps 0.8
  std::vector<Vec3> source(n), u_star(n);
  BedResult r;
  auto couple = [&] {
    const std::vector<Vec3> u = s.cell_velocity();
    for (std::size_t c = 0; c < n; ++c) {
      beta[c] = eps[c] < 1.0 ? gidaspow_beta(law, eps[c], kD, kRho, kMu, norm(u[c])) : 0.0;
      u_star[c] = u[c];
      source[c] = -beta[c] * u[c];  // particles at rest
    }
    s.set_particle_momentum(source, beta, u_star);
  };
  // Pressure at the centres just below and just above the bed.
  const int below = nz / 3 - 1, above = 2 * nz / 3;
  const double zb = grid.centre(0, 0, below).z, za = grid.centre(0, 0, above).z;
  auto bed_dp = [&] {
    const std::vector<double> p = s.pressure();
    return p[grid.index(0, 0, below)] - p[grid.index(0, 0, above)] - kRho * kG * (za - zb);
  };
  // Steady: the velocity is set by continuity at once; the pressure follows
  // beta's lagged slip and the incremental projection over some steps.
  double last = 0.0;
  for (r.steps = 1; r.steps <= 2000; ++r.steps) {
    couple();
    r.mass_imbalance = std::max(r.mass_imbalance, s.step().mass_imbalance);
    r.dp = bed_dp();
    if (std::fabs(r.dp - last) < 1e-12 * std::fabs(r.dp)) break;
    last = r.dp;
  }
  return r;
}

}  // namespace

// A consistency test: the drag is Ergun's own (Gidaspow's dense branch), so
// agreement checks the solver (the void-fraction weighting of the pressure
// gradient, the hydrostatic correction, the implicit drag), not the drag.
// The drag's independent references: tests/test_drag_law.cpp (single-sphere
// limits) and tests/test_fluidization.cpp (Wen & Yu's U_mf).
TEST(CfdPackedBed, ConsistencyPressureDropMatchesErgun) {
  for (double u : {0.002, 0.005, 0.01, 0.02}) {
    const BedResult r = run_bed(u, 36);
    const double expected = ergun(u);
    std::printf("packed bed U = %.3f m/s: dP %.4f Pa, Ergun %.4f Pa, error %.2e (%d steps, mass imbalance %.1e)\n", u,
                r.dp, expected, r.dp / expected - 1.0, r.steps, r.mass_imbalance);
    ASSERT_LT(r.steps, 2000) << "no steady state at U = " << u;
    EXPECT_NEAR(r.dp / expected, 1.0, 1e-3);
    EXPECT_LT(r.mass_imbalance, 1e-7);
  }
}

// A very stiff bed: beta dt / rho = 1e6 (beta 1e8, dt 0.1 s). The drag in
// the momentum diagonal and in the pressure-correction coefficient keeps the
// step stable: the velocity never overshoots U / eps, and the steady drop is
// Darcy's beta U L / eps^2 (the inertial part of Ergun left out here).
TEST(CfdPackedBed, StiffDragIsStable) {
  const Grid grid = Grid::uniform({0, 0, 0}, {0.004, 0.004, 0.03}, 2, 2, 30);
  Boundaries bc = test::all(BoundaryKind::free_slip);
  bc[4].kind = BoundaryKind::velocity_inlet;
  bc[4].velocity = {0, 0, 0.01};
  bc[5].kind = BoundaryKind::pressure_outlet;
  FluidProperties fluid;
  fluid.density = 10.0;
  fluid.viscosity = 1.5e-3;
  fluid.gravity = {0, 0, 0};
  SolverSettings settings;
  settings.time_step = 0.1;
  FlowSolver s(grid, bc, fluid, settings);
  const std::size_t n = grid.cells();
  const double eps_bed = 0.4, beta_bed = 1e8;
  std::vector<double> eps(n, 1.0), beta(n, 0.0);
  for (int k = 10; k < 20; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        eps[grid.index(i, j, k)] = eps_bed;
        beta[grid.index(i, j, k)] = beta_bed;
      }
  s.set_void_fraction(eps);
  s.set_particle_momentum(std::vector<Vec3>(n), beta, std::vector<Vec3>(n));
  for (int step = 0; step < 20; ++step) {
    s.step();
    for (const Vec3& u : s.cell_velocity()) EXPECT_LT(std::fabs(u.z), 0.01 / eps_bed * (1 + 1e-6));  // to the solver tolerance
  }
  const std::vector<double> p = s.pressure();
  const double dp = p[grid.index(0, 0, 9)] - p[grid.index(0, 0, 20)];
  const double darcy = beta_bed * 0.01 * 0.01 / (eps_bed * eps_bed);
  std::printf("stiff bed: dP %.6e Pa, Darcy %.6e Pa\n", dp, darcy);
  EXPECT_NEAR(dp / darcy, 1.0, 1e-4);
}
