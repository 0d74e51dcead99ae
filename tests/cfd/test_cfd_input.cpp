// Bad input is refused with words (verification 6).
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

// The message of the std::invalid_argument f throws ("" if none).
std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

Grid small() { return Grid::uniform({0, 0, 0}, {1, 1, 1}, 3, 3, 3); }

}  // namespace

TEST(CfdInput, NonIncreasingFacesRefused) {
  Grid g = small();
  g.y = {0.0, 0.5, 0.5, 1.0};
  const std::string m = refusal([&] { FlowSolver(g, Boundaries{}, FluidProperties{}, SolverSettings{}); });
  EXPECT_NE(m.find("strictly increasing"), std::string::npos) << m;
  EXPECT_NE(m.find("y[2]"), std::string::npos) << m;
  g.y = {0.0};
  EXPECT_NE(refusal([&] { FlowSolver(g, Boundaries{}, FluidProperties{}, SolverSettings{}); }).find("at least 2"),
            std::string::npos);
  EXPECT_NE(refusal([] { Grid::uniform({0, 0, 0}, {1, 1, 1}, 0, 2, 2); }).find("at least one cell"), std::string::npos);
  EXPECT_NE(refusal([] { Grid::uniform({1, 0, 0}, {0, 1, 1}, 2, 2, 2); }).find("strictly increasing"),
            std::string::npos);
}

TEST(CfdInput, UnpairedPeriodicRefused) {
  Boundaries b;
  b[2].kind = BoundaryKind::periodic;  // ymin only
  const std::string m = refusal([&] { FlowSolver(small(), b, FluidProperties{}, SolverSettings{}); });
  EXPECT_NE(m.find("pairs"), std::string::npos) << m;
  EXPECT_NE(m.find("ymax"), std::string::npos) << m;
}

TEST(CfdInput, WallMovingThroughItselfRefused) {
  Boundaries b;
  b[5].velocity = {1.0, 0.0, 0.5};
  const std::string m = refusal([&] { FlowSolver(small(), b, FluidProperties{}, SolverSettings{}); });
  EXPECT_NE(m.find("zmax"), std::string::npos) << m;
  EXPECT_NE(m.find("normal component"), std::string::npos) << m;
}

TEST(CfdInput, BadFluidOrSettingsRefused) {
  FluidProperties f;
  f.viscosity = -1e-5;
  EXPECT_NE(refusal([&] { FlowSolver(small(), Boundaries{}, f, SolverSettings{}); }).find("viscosity"),
            std::string::npos);
  f = FluidProperties{};
  f.density = 0.0;
  EXPECT_NE(refusal([&] { FlowSolver(small(), Boundaries{}, f, SolverSettings{}); }).find("density"),
            std::string::npos);
  SolverSettings s;
  s.time_step = -1.0;
  EXPECT_NE(refusal([&] { FlowSolver(small(), Boundaries{}, FluidProperties{}, s); }).find("time step"),
            std::string::npos);
  FlowSolver ok(small(), Boundaries{}, FluidProperties{}, SolverSettings{});
  EXPECT_NE(refusal([&] { ok.set_time_step(0.0); }).find("time step"), std::string::npos);
}

TEST(CfdInput, VoidFractionOutsideUnitIntervalRefused) {
  FlowSolver s(small(), Boundaries{}, FluidProperties{}, SolverSettings{});
  std::vector<double> eps(27, 0.5);
  eps[13] = 0.0;
  std::string m = refusal([&] { s.set_void_fraction(eps); });
  EXPECT_NE(m.find("cell 13"), std::string::npos) << m;
  EXPECT_NE(m.find("(0, 1]"), std::string::npos) << m;
  eps[13] = 1.2;
  EXPECT_NE(refusal([&] { s.set_void_fraction(eps); }).find("(0, 1]"), std::string::npos);
  eps[13] = std::nan("");
  EXPECT_NE(refusal([&] { s.set_void_fraction(eps); }).find("(0, 1]"), std::string::npos);
  eps.resize(26);
  EXPECT_NE(refusal([&] { s.set_void_fraction(eps); }).find("26 values"), std::string::npos);
  eps.assign(27, 1.0);
  EXPECT_EQ(refusal([&] { s.set_void_fraction(eps); }), "");
}

TEST(CfdInput, NegativeDragCoefficientRefused) {
  FlowSolver s(small(), Boundaries{}, FluidProperties{}, SolverSettings{});
  std::vector<Vec3> v(27);
  std::vector<double> beta(27, 1.0);
  beta[4] = -1.0;
  const std::string m = refusal([&] { s.set_particle_momentum(v, beta, v); });
  EXPECT_NE(m.find("cell 4"), std::string::npos) << m;
  EXPECT_NE(m.find(">= 0"), std::string::npos) << m;
}

// Still gas stays still, with grad p = rho g to round-off: in a closed box,
// and with a pressure outlet on the top or on a side (whose pressure carries
// the hydrostatic part along the face, docs/cfd.md).
TEST(CfdInput, StillGasStaysStill) {
  FluidProperties f;
  f.gravity = {1.0, -2.0, -9.81};
  const Grid grid{{0, 0.1, 0.3, 0.4}, {0, 0.2, 0.25, 0.4}, {0, 0.05, 0.2, 0.4, 0.45}};
  for (int outlet : {-1, 5, 1, 2}) {
    Boundaries b;
    if (outlet >= 0) {
      b[outlet].kind = BoundaryKind::pressure_outlet;
      b[outlet].pressure = 1e5;
    }
    FlowSolver s(grid, b, f, SolverSettings{});
    for (int i = 0; i < 5; ++i) s.step();
    EXPECT_LT(test::max_speed(s.cell_velocity()), 1e-12) << "outlet " << outlet;
    for (const Vec3& g : s.pressure_gradient()) EXPECT_LT(norm(g - f.density * f.gravity), 1e-9) << "outlet " << outlet;
  }
}

// The pressure gradient the particles feel along a periodic axis: the last
// cell's upper face is the first one (it was taken as a boundary face at a
// boundary pressure of 0, a lateral gradient of the size of the vertical one
// in the last layer of cells, which drove a periodic fluidized bed sideways
// at 1.6 m/s). 1-D flow up a column periodic in x and y, through a uniform
// particle force: every cell has the same gradient, and none across.
TEST(CfdInput, PressureGradientIsContinuousAcrossAPeriodicSeam) {
  FluidProperties f;
  f.gravity = {0.0, 0.0, -9.81};
  const Grid grid{{0, 0.1, 0.2, 0.3}, {0, 0.1, 0.25, 0.3}, {0, 0.1, 0.2, 0.3}};
  Boundaries b;
  for (int k : {0, 1, 2, 3}) b[k].kind = BoundaryKind::periodic;
  b[4].kind = BoundaryKind::velocity_inlet;
  b[4].velocity = {0, 0, 0.1};
  b[5].kind = BoundaryKind::pressure_outlet;
  FlowSolver s(grid, b, f, SolverSettings{});
  s.set_particle_momentum(std::vector<Vec3>(27, Vec3{0, 0, -50.0}), std::vector<double>(27, 0.0),
                          std::vector<Vec3>(27, Vec3{}));
  for (int i = 0; i < 50; ++i) s.step();
  const std::vector<Vec3> gp = s.pressure_gradient();
  for (std::size_t c = 0; c < gp.size(); ++c) {
    EXPECT_LT(std::fabs(gp[c].x) + std::fabs(gp[c].y), 1e-9) << "cell " << c;
    // dp/dz = rho g + source (eps = 1): the gas carries the particles' force
    // (to the pressure solver's convergence, 1e-11 of it).
    EXPECT_NEAR(gp[c].z, f.density * f.gravity.z - 50.0, 1e-8) << "cell " << c;
  }
}

// A bed edge: eps = 0.45 with a particle force in the lower four of eight
// cells, gas above, steady 1-D flow. Each face's gradient is its CV's mean
// of source/eps (face_fields.cpp), so the faces' mean at the bed's top cell
// is (3/4) of that cell's own and at the first gas cell (1/4) of it; the
// particles must feel their own cell's, rho g + source/eps, or the gas gets
// more momentum from them than they gave (docs/cfd.md, "Momentum
// bookkeeping"). Steady and without shear the face equation holds up to the
// gas's inertia where its interstitial speed changes at the edge, rho
// (u_bed^2 - u_gas^2) / (2 h) = 0.024 Pa/m at 0.01 m/s: the tolerance, 0.05
// Pa/m, is twice that; the faces' plain mean was off by 1,111 Pa/m there.
TEST(CfdInput, ParticlesFeelTheirOwnCellsGradientAtABedEdge) {
  FluidProperties f;
  f.gravity = {0.0, 0.0, -9.81};
  std::vector<double> z;
  for (int k = 0; k <= 8; ++k) z.push_back(0.01 * k);
  const Grid grid{{0, 0.01}, {0, 0.01}, z};
  Boundaries b;
  b[4].kind = BoundaryKind::velocity_inlet;
  b[4].velocity = {0, 0, 0.01};
  b[5].kind = BoundaryKind::pressure_outlet;
  for (int k : {0, 1, 2, 3}) b[k].kind = BoundaryKind::free_slip;
  FlowSolver s(grid, b, f, SolverSettings{});
  std::vector<double> eps(8, 1.0);
  std::vector<Vec3> source(8, Vec3{});
  for (int k = 0; k < 4; ++k) {
    eps[std::size_t(k)] = 0.45;
    source[std::size_t(k)] = {0, 0, -2000.0};
  }
  s.set_void_fraction(eps);
  s.set_particle_momentum(source, std::vector<double>(8, 0.0), std::vector<Vec3>(8, Vec3{}));
  for (int i = 0; i < 200; ++i) s.step();
  const std::vector<Vec3> gp = s.pressure_gradient();
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_NEAR(gp[k].z, f.density * f.gravity.z + source[k].z / eps[k], 0.05) << "cell " << k;
}
