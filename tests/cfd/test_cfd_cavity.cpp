// Lid-driven cavity at Re = 100 (verification 2): a unit square, walls
// no-slip, the lid y = 1 moving at U = 1 along x; 2-D as one cell in z with
// periodic z faces. The steady centreline profiles u(x = 0.5, y) and
// v(x, y = 0.5) are compared with Ghia, Ghia & Shin (1982), "High-Re solutions
// for incompressible flow using the Navier-Stokes equations and a multigrid
// method", J. Comput. Phys. 48:387-411, Table I (u) and Table II (v), Re = 100
// column (their 129 x 129 multigrid solution). Max deviation < 0.012 U on 48^2
// (the reasoning is at the check below).
#include <gtest/gtest.h>

#include <cmath>

#include <cstdio>

#include "../validation_table.hpp"
#include "cfd_test_support.hpp"

using namespace winnow;
using namespace winnow::cfd;

namespace {

// Ghia et al. (1982) Table I, Re = 100: u along the vertical centreline.
constexpr double kGhiaY[17] = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000,
                               0.4531, 0.2813, 0.1719, 0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
constexpr double kGhiaU[17] = {1.00000,  0.84123,  0.78871,  0.73722,  0.68717,  0.23151,  0.00332,  -0.13641, -0.20581,
                               -0.21090, -0.15662, -0.10150, -0.06434, -0.04775, -0.04192, -0.03717, 0.00000};
// Table II, Re = 100: v along the horizontal centreline.
constexpr double kGhiaX[17] = {1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000,
                               0.2344, 0.2266, 0.1563, 0.0938, 0.0781, 0.0703, 0.0625, 0.0000};
constexpr double kGhiaV[17] = {0.00000,  -0.05906, -0.07391, -0.08864, -0.10313, -0.16914, -0.22445, -0.24533, 0.05454,
                               0.17527,  0.17507,  0.16077,  0.12317,  0.10890,  0.10091,  0.09233,  0.00000};

// Linear interpolation in (xs, vs), xs increasing.
double interpolate(const std::vector<double>& xs, const std::vector<double>& vs, double x) {
  std::size_t i = 1;
  while (i + 1 < xs.size() && xs[i] < x) ++i;
  const double t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return vs[i - 1] + t * (vs[i] - vs[i - 1]);
}

struct CavityResult {
  double u_dev = 0.0, v_dev = 0.0;
  double u_min = 0.0, v_min = 0.0, v_max = 0.0;  // centreline extremes
  int steps = 0;
  bool steady = false;  // the velocity stopped changing before the step limit
  double seconds_per_step = 0.0;
  int pressure_iterations = 0;
};

// `record`, if given, names the centreline profiles' tables (RECORD_u: y, u;
// RECORD_v: x, v) for the validation report.
CavityResult run_cavity(int n, bool multigrid, const char* record = nullptr) {
  const Grid grid = Grid::uniform({0, 0, 0}, {1, 1, 1.0 / n}, n, n, 1);
  Boundaries bc = test::all(BoundaryKind::no_slip);
  bc[4].kind = bc[5].kind = BoundaryKind::periodic;
  bc[3].velocity = {1.0, 0.0, 0.0};
  FluidProperties fluid;
  fluid.density = 1.0;
  fluid.viscosity = 0.01;  // Re = U L rho / mu = 100
  fluid.gravity = {0, 0, 0};
  SolverSettings settings;
  settings.time_step = 1.0 / n;  // Courant number about 1: convection is implicit (upwind + deferred correction)
  settings.multigrid = multigrid;
  FlowSolver s(grid, bc, fluid, settings);
  CavityResult r;
  double seconds = 0.0;
  std::vector<Vec3> last = s.cell_velocity();
  for (r.steps = 1; r.steps <= 5000; ++r.steps) {
    const StepStats st = s.step();
    seconds += st.seconds;
    r.pressure_iterations += st.pressure_iterations;
    if (r.steps % 20 == 0) {
      const std::vector<Vec3> now = s.cell_velocity();
      if (test::max_abs_difference(now, last) / (20 * settings.time_step) < 1e-6) {
        r.steady = true;
        break;
      }
      last = now;
    }
  }
  r.seconds_per_step = seconds / r.steps;
  // u on the x-faces at x = 0.5 (face n/2), v on the y-faces at y = 0.5.
  const std::vector<double> u = s.face_velocity(0), v = s.face_velocity(1);
  std::vector<double> ys{0.0}, us{0.0}, xs{0.0}, vs{0.0};
  for (int j = 0; j < n; ++j) {
    ys.push_back(grid.centre(0, j, 0).y);
    us.push_back(u[std::size_t(n / 2) + std::size_t(n + 1) * j]);
    xs.push_back(grid.centre(j, 0, 0).x);
    vs.push_back(v[std::size_t(j) + std::size_t(n) * (n / 2)]);
  }
  ys.push_back(1.0);
  us.push_back(1.0);
  xs.push_back(1.0);
  vs.push_back(0.0);
  if (record) {
    validation::ValidationTable tu(std::string(record) + "_u", {"y", "u"}), tv(std::string(record) + "_v", {"x", "v"});
    for (std::size_t k = 0; k < ys.size(); ++k) tu.add({ys[k], us[k]});
    for (std::size_t k = 0; k < xs.size(); ++k) tv.add({xs[k], vs[k]});
  }
  for (double x : us) r.u_min = std::min(r.u_min, x);
  for (double x : vs) {
    r.v_min = std::min(r.v_min, x);
    r.v_max = std::max(r.v_max, x);
  }
  for (int k = 0; k < 17; ++k) {
    r.u_dev = std::max(r.u_dev, std::fabs(interpolate(ys, us, kGhiaY[k]) - kGhiaU[k]));
    r.v_dev = std::max(r.v_dev, std::fabs(interpolate(xs, vs, kGhiaX[k]) - kGhiaV[k]));
  }
  return r;
}

}  // namespace

TEST(CfdCavity, Re100MatchesGhia) {
  const CavityResult r = run_cavity(48, true, "cavity_48");
  validation::ValidationTable t("cavity_48", {"u_deviation", "v_deviation", "tolerance", "steady", "steps"});
  t.add({r.u_dev, r.v_dev, 0.012, r.steady ? 1.0 : 0.0, double(r.steps)});
  validation::ValidationTable gu("ghia_u", {"y", "u"}), gv("ghia_v", {"x", "v"});
  for (int k = 0; k < 17; ++k) {
    gu.add({kGhiaY[k], kGhiaU[k]});
    gv.add({kGhiaX[k], kGhiaV[k]});
  }
  std::printf("cavity Re 100, 48^2: max |u - Ghia| %.4f, max |v - Ghia| %.4f (%d steps, %.2f ms/step, %.1f pressure it/step)\n",
              r.u_dev, r.v_dev, r.steps, 1e3 * r.seconds_per_step, double(r.pressure_iterations) / r.steps);
  ASSERT_TRUE(r.steady) << "no steady state within " << r.steps << " steps: the comparison would be meaningless";
  // 0.012 of the lid speed, the sum of two known errors: Ghia's own 129^2
  // solution sits 0.005-0.009 off the converged one (Re100Resolution below:
  // the deviation levels off there from 32^2 to 96^2 instead of falling),
  // and 48^2 carries up to 0.003 of its own (second-order extrapolation of
  // the extremes below: 0.0014 for u_min, 0.0028 for v_min). Measured: u
  // 0.0051, v 0.0076. The former 0.03 let an extra 2 % of the lid speed
  // through; now an extra error above 0.7 % of it fails.
  EXPECT_LT(r.u_dev, 0.012);
  EXPECT_LT(r.v_dev, 0.012);
}

// Grid refinement (measured: 32^2 / 64^2 / 96^2 give u_min -0.2108 / -0.2134
// / -0.2137, v_min -0.2476 / -0.2526 / -0.2534, v_max 0.1762 / 0.1789 /
// 0.1793, extrapolating at second order to about -0.2139, -0.2540, 0.1796).
// Ghia's tabulated extremes near those points are -0.2109, -0.2453, 0.1753:
// their 129^2 solution is itself several thousandths off the converged one,
// so the deviation from Ghia levels off at 0.005-0.009 instead of falling.
// Asserted: the extremes converge at second order. Their change from 64^2
// to 96^2 is below a third of that from 32^2 to 64^2 (second order gives
// (1/32^2 - 1/64^2) / (1/64^2 - 1/96^2) = 5.4 times less; the figures above: 6.2-8.7).
TEST(CfdCavity, Re100Resolution) {
  CavityResult r[3];
  const int sizes[3] = {32, 64, 96};
  validation::ValidationTable t("cavity_resolution", {"cells", "u_deviation", "v_deviation", "u_min", "v_min", "v_max"});
  for (int k = 0; k < 3; ++k) {
    const int n = sizes[k];
    r[k] = run_cavity(n, true);
    t.add({double(n), r[k].u_dev, r[k].v_dev, r[k].u_min, r[k].v_min, r[k].v_max});
    EXPECT_TRUE(r[k].steady) << n << "^2: no steady state within " << r[k].steps << " steps";
    std::printf("cavity %d^2: max |u - Ghia| %.4f, max |v - Ghia| %.4f, u_min %.4f, v_min %.4f, v_max %.4f (%d steps)\n",
                n, r[k].u_dev, r[k].v_dev, r[k].u_min, r[k].v_min, r[k].v_max, r[k].steps);
  }
  EXPECT_LT(3.0 * std::fabs(r[2].u_min - r[1].u_min), std::fabs(r[1].u_min - r[0].u_min));
  EXPECT_LT(3.0 * std::fabs(r[2].v_min - r[1].v_min), std::fabs(r[1].v_min - r[0].v_min));
  EXPECT_LT(3.0 * std::fabs(r[2].v_max - r[1].v_max), std::fabs(r[1].v_max - r[0].v_max));
}
