// Fluidization through `winnow run` (issue 6), on a bed with no side walls
// (periodic in x and y, so no wall friction carries any of its weight):
// 1,280 beads of 1.2 mm and 1000 kg/m³ (the bubbling bed's) in air.
//
// * Above minimum fluidization (U = 0.7 m/s, about 2 U_mf) the time-averaged
//   bed pressure drop equals the bed's buoyant weight per area,
//   W/A = N m_p (1 − ρ_g/ρ_p) g / A, within 3%.
// * Below it the bed is a packed bed: from its pressure drops at 0.10 and
//   0.20 m/s, ΔP = a U + b U² (Ergun's form), the velocity at which
//   ΔP reaches W/A is the bed's minimum fluidization velocity; it lies within
//   15% of Wen & Yu (1966): Re_mf = sqrt(33.7² + 0.0408 Ar) − 33.7
//   (verification.md), here U_mf = 0.338 m/s.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/coupled_run.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kD = 1.2e-3, kRhoP = 1000.0, kRhoG = 1.205, kMu = 1.8e-5, kG = 9.81;
constexpr int kBeads = 8 * 8 * 20;
constexpr double kSide = 0.012, kHeight = 0.06;

// The case: the beads on a loose lattice (8 x 8 x 20 at 1.5 mm) between a
// floor and a lid, periodic in x and y for both solvers; 4 x 4 x 20 cells.
std::string bed_case(double inlet_velocity, const fs::path& dir) {
  std::ostringstream s;
  s << "[simulation]\nend_time = 1.0\nrayleigh_fraction = 0.2\ngravity = [0.0, 0.0, -9.81]\n"
    << "[[material]]\nname = \"beads\"\nyoung_modulus = 1.0e6\npoisson_ratio = 0.33\ndensity = " << kRhoP
    << "\nrestitution = 0.9\nfriction = 0.1\n"
    << "[[wall]]\ntype = \"plane\"\nmaterial = \"beads\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n"
    << "[[wall]]\ntype = \"plane\"\nmaterial = \"beads\"\npoint = [0.0, 0.0, " << kHeight
    << "]\nnormal = [0.0, 0.0, -1.0]\n"
    << "[domain]\nperiodic = [\"x\", \"y\"]\nmin = [0.0, 0.0, 0.0]\nmax = [" << kSide << ", " << kSide << ", "
    << kHeight << "]\n"
    << "[[lattice]]\nmaterial = \"beads\"\ndiameter = " << kD
    << "\ncount = [8, 8, 20]\nspacing = 0.0015\norigin = [0.00075, 0.00075, 0.0008]\njitter = 0.0001\nseed = 5\n"
    << "[coupling]\ndrag_law = \"gidaspow\"\n"
    << "[cfd]\nmin = [0.0, 0.0, 0.0]\nmax = [" << kSide << ", " << kSide << ", " << kHeight
    << "]\ncells = [4, 4, 20]\ntime_step = 2.0e-4\ndensity = " << kRhoG << "\nviscosity = " << kMu << "\n"
    << "[cfd.boundary.xmin]\ntype = \"periodic\"\n[cfd.boundary.xmax]\ntype = \"periodic\"\n"
    << "[cfd.boundary.ymin]\ntype = \"periodic\"\n[cfd.boundary.ymax]\ntype = \"periodic\"\n"
    << "[cfd.boundary.zmin]\ntype = \"velocity_inlet\"\nvelocity = [0.0, 0.0, " << inlet_velocity << "]\n"
    << "[cfd.boundary.zmax]\ntype = \"pressure_outlet\"\npressure = 0.0\n"
    << "[output]\ndirectory = \"" << (dir / "out").string() << "\"\ninterval = 0.1\n";
  return s.str();
}

// Runs the bed at `u` to `end_time`; the mean bed pressure drop over
// [average_from, end_time] from monitors.csv.
double mean_pressure_drop(double u, double end_time, double average_from, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_fluidization_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "case.toml";
  std::ofstream(path) << bed_case(u, dir);
  winnow::CoupledRunOptions o;
  o.end_time = end_time;
  o.winnow_binary = WINNOW_BINARY;
  o.plots = false;
  std::FILE* log = std::tmpfile();
  winnow::run_coupled_case(path.string(), o, log);
  std::fclose(log);
  std::ifstream in(dir / "out" / "monitors.csv");
  std::string line;
  std::getline(in, line);
  double sum = 0.0;
  int n = 0;
  while (std::getline(in, line)) {
    const double t = std::stod(line);
    const double dp = std::stod(line.substr(line.find(',') + 1));
    if (t >= average_from - 1e-12) {
      sum += dp;
      ++n;
    }
  }
  fs::remove_all(dir);
  return n > 0 ? sum / n : NAN;
}

double weight_per_area() {
  const double volume = kBeads * kPi / 6.0 * kD * kD * kD;
  return volume * (kRhoP - kRhoG) * kG / (kSide * kSide);
}

double wen_yu_minimum_fluidization() {
  const double ar = kRhoG * (kRhoP - kRhoG) * kG * kD * kD * kD / (kMu * kMu);
  const double re = std::sqrt(33.7 * 33.7 + 0.0408 * ar) - 33.7;
  return re * kMu / (kRhoG * kD);
}

}  // namespace

TEST(Fluidization, PressureDropPlateausAtTheBedWeight) {
  const double w = weight_per_area();
  const double dp = mean_pressure_drop(0.7, 0.6, 0.2, "plateau");
  std::printf("  U 0.7 m/s: mean bed pressure drop %.2f Pa over 0.2-0.6 s; buoyant weight per area %.2f Pa (%+.2f%%)\n",
              dp, w, 100.0 * (dp / w - 1.0));
  EXPECT_NEAR(dp / w, 1.0, 0.03);
}

TEST(Fluidization, MinimumFluidizationVelocityMatchesWenYu) {
  const double u1 = 0.10, u2 = 0.20;
  const double dp1 = mean_pressure_drop(u1, 0.35, 0.25, "fixed1"), dp2 = mean_pressure_drop(u2, 0.35, 0.25, "fixed2");
  // dp = a u + b u^2 through both points; U_mf where it reaches W/A.
  const double b = (dp2 / u2 - dp1 / u1) / (u2 - u1), a = dp1 / u1 - b * u1;
  const double w = weight_per_area();
  const double umf = b > 0.0 ? (-a + std::sqrt(a * a + 4.0 * b * w)) / (2.0 * b) : w / a;
  const double wen_yu = wen_yu_minimum_fluidization();
  std::printf("  packed bed: dp %.2f Pa at %.2f m/s, %.2f Pa at %.2f m/s; U_mf %.4f m/s, Wen-Yu %.4f m/s (%+.1f%%)\n",
              dp1, u1, dp2, u2, umf, wen_yu, 100.0 * (umf / wen_yu - 1.0));
  EXPECT_LT(dp2, w) << "the bed must still be packed at " << u2 << " m/s";
  EXPECT_NEAR(umf / wen_yu, 1.0, 0.15);
}
