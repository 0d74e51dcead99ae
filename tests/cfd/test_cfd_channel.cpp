// Laminar plane channel through a velocity inlet and a pressure outlet (not
// periodic): walls at y = 0 and y = h, a uniform inlet of U at x = 0, a
// pressure outlet at x = L = 8 h, one periodic cell along z. At Re = rho U h
// / mu = 10 the entrance length is about 0.9 h (Durst, Ray, Uensal & Bayoumi
// 2005, L_e/h = 0.631/(1 + 0.044 Re) + 0.0442 Re, h the channel height), so
// the downstream half, x > 4 h, is fully developed:
//   u(y) = 6 U (y/h) (1 - y/h)     (u_max = 1.5 U)
//   dp/dx = -12 mu U / h^2.
// The same with a distributor inlet: a single slot in the middle quarter of
// the inlet (a jet of 4 U at the same flow rate) recovers the same profile.
#include <gtest/gtest.h>

#include <cmath>

#include <cstdio>

#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

constexpr double kH = 1.0, kU = 1.0, kRho = 1.0, kMu = 0.1, kL = 8.0 * kH, kDepth = 0.1;

struct Channel {
  double profile = 0.0;   // max |u - parabola| over the downstream half, / u_max
  double gradient = 0.0;  // |dp/dx / (-12 mu U / h^2) - 1|
  double seconds = 0.0;
  int steps = 0;
};

Channel channel(int ny, const std::vector<Opening>& openings) {
  const int nx = 8 * ny / 2;  // dx = 2 dy
  const Grid grid{stretched_faces(0.0, kL, nx, 0.0), stretched_faces(0.0, kH, ny, 0.0), {0.0, kDepth}};
  Boundaries bc = test::all(BoundaryKind::no_slip);
  bc[0].kind = BoundaryKind::velocity_inlet;
  bc[0].velocity = {kU, 0.0, 0.0};
  bc[0].openings = openings;
  bc[1].kind = BoundaryKind::pressure_outlet;
  bc[4].kind = bc[5].kind = BoundaryKind::periodic;
  FluidProperties fluid;
  fluid.density = kRho;
  fluid.viscosity = kMu;
  fluid.gravity = {0.0, 0.0, 0.0};
  SolverSettings settings;
  settings.time_step = 0.5 * (kL / nx) / kU;  // Courant 0.5 at the mean speed
  FlowSolver s(grid, bc, fluid, settings);
  Channel r;
  // The profile is compared only once it has stopped changing.
  constexpr int kMaxSteps = 20000;
  r.steps = test::run_to_steady(s, 1e-8, kMaxSteps);
  EXPECT_LT(r.steps, kMaxSteps) << "no steady state within " << kMaxSteps << " steps (" << ny << " cells across)";
  const std::vector<double> u = s.face_velocity(0), p = s.pressure();
  const double u_max = 1.5 * kU;
  for (int i = nx / 2; i <= nx; ++i)  // x-faces of the downstream half
    for (int j = 0; j < ny; ++j) {
      const double y = grid.centre(0, j, 0).y / kH;
      const double exact = 6.0 * kU * y * (1.0 - y);
      r.profile = std::max(r.profile, std::fabs(u[std::size_t(i) + std::size_t(nx + 1) * j] - exact) / u_max);
    }
  // dp/dx: least-squares slope of the centre-row pressure over the downstream half.
  double sx = 0, sp = 0, sxx = 0, sxp = 0, count = 0;
  for (int i = nx / 2; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = grid.centre(i, j, 0).x, pc = p[grid.index(i, j, 0)];
      sx += x, sp += pc, sxx += x * x, sxp += x * pc, count += 1;
    }
  const double slope = (count * sxp - sx * sp) / (count * sxx - sx * sx);
  r.gradient = std::fabs(slope / (-12.0 * kMu * kU / (kH * kH)) - 1.0);
  r.seconds = s.time();
  return r;
}

// The slot: y in [3/8, 5/8] h over the whole depth (in the inlet face's
// tangential coordinates a = y, b = z).
std::vector<Opening> slot() { return {Opening{0.375 * kH, 0.0, 0.625 * kH, kDepth}}; }

}  // namespace

TEST(CfdChannel, InletOutletChannelDevelopsThePoiseuilleProfile) {
  const Channel c = channel(16, {});
  std::printf("channel Re 10, 64 x 16, uniform inlet: profile error %.3e of u_max, dp/dx error %.3e (%d steps, t = %.1f)\n",
              c.profile, c.gradient, c.steps, c.seconds);
  EXPECT_LT(c.profile, 0.01);
  EXPECT_LT(c.gradient, 0.01);
}

TEST(CfdChannel, SlotJetRecoversTheDevelopedProfile) {
  const Channel c = channel(16, slot());
  std::printf("channel Re 10, 64 x 16, slot inlet (jet 4 U): profile error %.3e of u_max, dp/dx error %.3e (%d steps)\n",
              c.profile, c.gradient, c.steps);
  EXPECT_LT(c.profile, 0.01);
  EXPECT_LT(c.gradient, 0.01);
}

// Second order in the grid: profile and dp/dx errors fall by about 4 per
// halving (observed order at least 1.8: the scheme's 2 less a margin; the
// docs' figures give 1.93-1.99), slot and uniform inlet alike.
TEST(CfdChannel, Convergence) {
  Channel pc{}, pj{};
  for (int ny : {8, 16, 32}) {
    const Channel c = channel(ny, {}), j = channel(ny, slot());
    std::printf("ny = %2d: uniform inlet profile %.3e, dp/dx %.3e; slot profile %.3e, dp/dx %.3e\n", ny, c.profile,
                c.gradient, j.profile, j.gradient);
    if (ny > 8) {
      EXPECT_GT(std::log2(pc.profile / c.profile), 1.8) << "uniform inlet, ny = " << ny;
      EXPECT_GT(std::log2(pc.gradient / c.gradient), 1.8) << "uniform inlet, ny = " << ny;
      EXPECT_GT(std::log2(pj.profile / j.profile), 1.8) << "slot, ny = " << ny;
      EXPECT_GT(std::log2(pj.gradient / j.gradient), 1.8) << "slot, ny = " << ny;
    }
    pc = c;
    pj = j;
  }
}
