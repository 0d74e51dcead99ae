// Fluidization through `winnow run` (issue 6), on a bed with no side walls
// (periodic in x and y, so no wall friction carries any of its weight):
// 1,280 beads of 1.2 mm and 1000 kg/m³ (the bubbling bed's) in air.
//
// * Above minimum fluidization (U = 0.7 m/s, about 2 U_mf) the bed's
//   momentum balance: over a long window the beads' momentum does not
//   change, so the bed pressure drop times the area plus what the walls
//   carry (the floor: beads resting on it and slugs landing on it, about 2 %
//   of the weight here; wall_load.csv) equals the buoyant weight
//   W = N m_p (1 − ρ_g/ρ_p) g, within 3 %, over 0.5–1.5 s (after the
//   start-up's first slugs). Why 3 %: the scheme's own momentum error at
//   this grid, +1.9 % over 0.5–2 s, falling with the cell size (+3.0, +1.9,
//   +0.6 % at 6, 3, 1.5 mm; docs/cfd.md, "Momentum bookkeeping"), plus about
//   twice the window's standard error (0.4 %, from batch means of 0.1 s, one
//   slugging period each; asserted below 3 % so a noisy run cannot pass by
//   luck). The pressure drop alone against W (the check before) passed a
//   bed driven sideways by a wrong pressure gradient and failed a right one:
//   the floor's share and the error cancelled. (Measured: +1.9 %.)
// * Below it the bed is a packed bed: from its pressure drops at 0.10 and
//   0.20 m/s, ΔP = a U + b U² (Ergun's form), the velocity at which
//   ΔP reaches W/A is the bed's minimum fluidization velocity; it lies within
//   5% of Wen & Yu (1966): Re_mf = sqrt(33.7² + 0.0408 Ar) − 33.7
//   (docs/verification-references.md), here U_mf = 0.338 m/s. Why 5 %: the
//   packed bed's pressure drops are steady (standard errors under 0.1 %) and
//   the fit through two points is exact for Ergun's form, which is the drag
//   law's (Gidaspow's Ergun branch), so the U_mf measured is Ergun's at
//   this bed's settled packing. Wen & Yu's constants are Ergun's for spheres
//   at ε_mf ≈ 0.41 (1/ε³ = 14); U_mf ∝ ε³/(1 − ε) moves 9 % per 0.01 of ε.
//   So 5 % holds the packing within about ±0.005 of that ε and the drag to
//   5 %, for the points of one packing (see the test). (Measured: +0.5 %.
//   The former 15 % let a third of the drag go.)
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/coupled_run.hpp"
#include "validation_table.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kD = 1.2e-3, kRhoP = 1000.0, kRhoG = 1.205, kMu = 1.8e-5, kG = 9.81;
constexpr int kBeads = 8 * 8 * 20;
constexpr double kSide = 0.012, kHeight = 0.06;

// The case: the beads on a loose lattice (8 x 8 x 20 at 1.5 mm) between a
// floor and a lid, periodic in x and y for both solvers; 4 x 4 x 20 cells.
std::string bed_case(double inlet_velocity, const fs::path& dir, const std::string& schedule = "") {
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
    << schedule << "[cfd.boundary.zmax]\ntype = \"pressure_outlet\"\npressure = 0.0\n"
    << "[output]\ndirectory = \"" << (dir / "out").string() << "\"\ninterval = 0.1\nwall_load_interval = 0.01\n";
  return s.str();
}

// The bed pressure drop over [average_from, end_time] from monitors.csv:
// its mean, and the standard error of that mean from batch means (the
// window cut into `batches` equal spans, whose means are nearly
// independent when a span is longer than the signal's correlation time).
struct PressureDrop {
  double mean = NAN;
  double standard_error = NAN;
  double bed_height = NAN;  // its mean over the same window (monitors.csv)
};

// One run of the bed through `winnow run`: monitors.csv's rows (time, bed
// pressure drop, bed height).
struct Monitor {
  double time, pressure_drop, bed_height;
};

fs::path run_folder(const std::string& name) {
  return fs::temp_directory_path() / ("winnow_fluidization_" + name + "_" + std::to_string(::getpid()));
}

// wall_load.csv's rows: the walls' mean vertical force on the beads over
// the interval ending at `time` (docs/case-file.md, "Wall load").
struct WallRow {
  double time, force_z;
};

std::vector<WallRow> read_wall_load(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<WallRow> rows;
  while (std::getline(in, line)) {
    const std::size_t c3 = line.rfind(',');
    rows.push_back({std::stod(line), std::stod(line.substr(c3 + 1))});
  }
  return rows;
}

std::vector<Monitor> run_bed(const std::string& case_text, double end_time, const std::string& name,
                             std::vector<WallRow>* wall = nullptr) {
  const fs::path dir = run_folder(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "case.toml";
  std::ofstream(path) << case_text;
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
  std::vector<Monitor> rows;
  while (std::getline(in, line)) {
    const std::size_t c1 = line.find(','), c2 = line.find(',', c1 + 1);
    rows.push_back({std::stod(line), std::stod(line.substr(c1 + 1)), std::stod(line.substr(c2 + 1))});
  }
  if (wall) *wall = read_wall_load(dir / "out" / "wall_load.csv");
  fs::remove_all(dir);
  return rows;
}

// The pressure drop's mean over [from, to] and its standard error from
// batch means.
PressureDrop window_mean(const std::vector<Monitor>& rows, double from, double to, int batches) {
  std::vector<double> sum(batches, 0.0);
  std::vector<int> count(batches, 0);
  double height_sum = 0.0;
  const double span = (to - from) / batches;
  for (const Monitor& m : rows) {
    if (m.time < from - 1e-12 || m.time > to + 1e-12) continue;
    height_sum += m.bed_height;
    const int b = std::min(batches - 1, int((m.time - from) / span));
    sum[b] += m.pressure_drop;
    ++count[b];
  }
  PressureDrop r;
  std::vector<double> means;
  for (int b = 0; b < batches; ++b)
    if (count[b] > 0) means.push_back(sum[b] / count[b]);
  if (int(means.size()) != batches) return r;
  double mean = 0.0, var = 0.0;
  for (double m : means) mean += m / batches;
  for (double m : means) var += (m - mean) * (m - mean) / (batches - 1);
  r.mean = mean;
  r.standard_error = std::sqrt(var / batches);
  int samples = 0;
  for (int c : count) samples += c;
  r.bed_height = height_sum / samples;
  return r;
}

// The momentum balance's mean over [from, to]: each monitor row's pressure
// drop plus the walls' load per area over the wall_load.csv interval that
// holds it (rows every 0.01 s, stamped at their interval's end).
PressureDrop balance_mean(std::vector<Monitor> rows, const std::vector<WallRow>& wall, double from, double to,
                          int batches) {
  for (Monitor& m : rows) {
    const auto it = std::lower_bound(wall.begin(), wall.end(), m.time - 1e-12,
                                     [](const WallRow& r, double t) { return r.time < t; });
    if (it != wall.end()) m.pressure_drop += it->force_z / (kSide * kSide);
  }
  return window_mean(rows, from, to, batches);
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
  std::vector<WallRow> wall;
  const double from = 0.5, to = 1.5;
  const std::vector<Monitor> rows = run_bed(bed_case(0.7, run_folder("plateau")), to, "plateau", &wall);
  // Batches of 0.1 s, about one period; the walls' load per area in each
  // batch is added to its pressure drop: the momentum balance.
  const int batches = 10;
  const PressureDrop dp = window_mean(rows, from, to, batches);
  const PressureDrop balance = balance_mean(rows, wall, from, to, batches);
  std::printf("  U 0.7 m/s over 0.5-1.5 s: mean bed pressure drop %.2f Pa (standard error %.2f), plus the walls' load "
              "%.2f Pa (standard error %.2f); buoyant weight per area %.2f Pa (%+.2f%%)\n",
              dp.mean, dp.standard_error, balance.mean, balance.standard_error, w, 100.0 * (balance.mean / w - 1.0));
  winnow::validation::ValidationTable("fluidization_plateau", {"velocity", "pressure_drop", "standard_error",
                                                               "weight_per_area", "tolerance", "with_walls"})
      .add({0.7, dp.mean, dp.standard_error, w, 0.03, balance.mean});
  EXPECT_LT(balance.standard_error / w, 0.03) << "too noisy for the 3 % below to mean anything";
  EXPECT_NEAR(balance.mean / w, 1.0, 0.03);
}

TEST(Fluidization, MinimumFluidizationVelocityMatchesWenYu) {
  // Both points on one packing: poured and settled at 0.10 m/s, then the
  // inlet steps to 0.20 m/s (a schedule). Two separate pours differ by up to
  // 4 % at 0.20 m/s (seeds 5, 6 of the lattice: 40.3 and 42.1 Pa), which
  // moves the fitted curvature b, and so U_mf, by 5 %: the fit would then
  // measure which packings were drawn, not the drag law at one packing.
  const double u1 = 0.10, u2 = 0.20;
  const std::string schedule = "schedule = [[0.0, 0.1], [0.35, 0.1], [0.35, 0.2]]\n";
  const std::vector<Monitor> rows = run_bed(bed_case(1.0, run_folder("fixed"), schedule), 0.6, "fixed");
  const PressureDrop p1 = window_mean(rows, 0.25, 0.35, 8), p2 = window_mean(rows, 0.5, 0.6, 8);
  const double dp1 = p1.mean, dp2 = p2.mean;
  // dp = a u + b u^2 through both points; U_mf where it reaches W/A.
  const double b = (dp2 / u2 - dp1 / u1) / (u2 - u1), a = dp1 / u1 - b * u1;
  const double w = weight_per_area();
  const double umf = b > 0.0 ? (-a + std::sqrt(a * a + 4.0 * b * w)) / (2.0 * b) : w / a;
  const double wen_yu = wen_yu_minimum_fluidization();
  std::printf("  packed bed: dp %.2f Pa (standard error %.3f) at %.2f m/s, %.2f Pa (%.3f) at %.2f m/s; U_mf %.4f m/s, "
              "Wen-Yu %.4f m/s (%+.1f%%)\n",
              dp1, p1.standard_error, u1, dp2, p2.standard_error, u2, umf, wen_yu, 100.0 * (umf / wen_yu - 1.0));
  winnow::validation::ValidationTable("minimum_fluidization", {"u_mf", "wen_yu", "tolerance"})
      .add({umf, wen_yu, 0.05});
  EXPECT_LT(dp2, w) << "the bed must still be packed at " << u2 << " m/s";
  EXPECT_LT(std::max(p1.standard_error / dp1, p2.standard_error / dp2), 1e-3) << "the packed bed is not steady";
  EXPECT_NEAR(umf / wen_yu, 1.0, 0.05);
}

// The long version, run by scripts/validate (docs/validation/fluidization.md)
// and skipped otherwise: the rising fluidization curve, each velocity from
// 0.05 to 0.9 m/s from the same loose packing (packed velocities over 0.35
// s, averaged from 0.25 s; fluidized ones over 0.6 s, from 0.2 s). Asserted:
// the packed branch's pressure drop rises with the velocity and stays below
// the bed weight, and the mean of the momentum balances (pressure drop plus
// the walls' load, as the short test's) from 1.5 U_mf (Wen & Yu) up is the
// bed weight within 3 %: each has a standard error of about
// 2 % (see the top), their mean of four about 1 %, so 3 % is three of them.
TEST(Fluidization, CurveRisesToThePlateauLongVersion) {
  if (winnow::validation::ValidationTable::folder().empty())
    GTEST_SKIP() << "the long version: run by scripts/validate (WINNOW_VALIDATION_OUT)";
  const double w = weight_per_area(), umf = wen_yu_minimum_fluidization();
  winnow::validation::ValidationTable t("fluidization_curve", {"velocity", "pressure_drop", "standard_error",
                                                               "bed_height", "weight_per_area", "wen_yu_u_mf",
                                                               "with_walls"});
  double last_packed = 0.0, plateau = 0.0;
  int plateau_points = 0;
  for (double u : {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7, 0.8, 0.9}) {
    const bool packed = u < umf;
    std::vector<WallRow> wall;
    const double end = packed ? 0.35 : 0.6, from = packed ? 0.25 : 0.2;
    const int batches = packed ? 8 : 4;
    const std::vector<Monitor> rows = run_bed(bed_case(u, run_folder("curve")), end, "curve", &wall);
    const PressureDrop dp = window_mean(rows, from, end, batches), both = balance_mean(rows, wall, from, end, batches);
    std::printf("  U %.2f m/s: %.2f Pa (standard error %.2f), with the walls' load %.2f Pa, bed height %.2f mm\n", u,
                dp.mean, dp.standard_error, both.mean, 1e3 * dp.bed_height);
    t.add({u, dp.mean, dp.standard_error, dp.bed_height, w, umf, both.mean});
    if (packed) {
      EXPECT_GT(dp.mean, last_packed) << u << " m/s";
      EXPECT_LT(dp.mean, w) << u << " m/s";
      last_packed = dp.mean;
    } else if (u >= 1.5 * umf) {
      plateau += both.mean / w;
      ++plateau_points;
    }
  }
  ASSERT_EQ(plateau_points, 4);
  EXPECT_NEAR(plateau / plateau_points, 1.0, 0.03);  // the momentum balance, as the short test's
}

// The falling branch, run by scripts/validate and skipped otherwise: one run
// whose inlet (a schedule, docs/cfd.md "Inlet schedules") starts the bed at
// 0.9 m/s and lowers the velocity step by step to 0.05 m/s. Fluidized
// velocities are held 0.5 s and averaged over their last 0.4 s (four
// batches of 0.1 s, about one slugging period each, as the rising
// branch's); packed ones held 0.2 s and averaged over their last 0.1 s
// (eight batches: the packed bed is steady once the gas has followed the
// step, within a few ms). Asserted, as for the rising branch: the mean of
// the momentum balances from 1.5 U_mf (Wen & Yu) up is the bed weight within 3 %
// (statistics, see the top), and the packed branch rises with the velocity
// and stays below the bed weight. Reported, not asserted: the U_mf of the
// defluidized packing (the Ergun-form fit through 0.10 and 0.20 m/s, as the
// rising branch's), and the hysteresis, which depends on how loosely the
// bed settles when the gas stops carrying it.
TEST(Fluidization, FallingBranchLongVersion) {
  if (winnow::validation::ValidationTable::folder().empty())
    GTEST_SKIP() << "the long version: run by scripts/validate (WINNOW_VALIDATION_OUT)";
  const double w = weight_per_area(), umf = wen_yu_minimum_fluidization();
  struct Hold {
    double velocity, duration;
  };
  std::vector<Hold> holds;
  for (double u : {0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35}) holds.push_back({u, 0.5});
  for (double u : {0.3, 0.25, 0.2, 0.15, 0.1, 0.05}) holds.push_back({u, 0.2});
  // The schedule: velocity = 1 m/s times these factors, a step at each hold's end.
  std::ostringstream schedule;
  schedule << "schedule = [[0.0, " << holds[0].velocity << "]";
  double t = 0.0;
  for (std::size_t k = 1; k < holds.size(); ++k) {
    t += holds[k - 1].duration;
    schedule << ", [" << t << ", " << holds[k - 1].velocity << "], [" << t << ", " << holds[k].velocity << "]";
  }
  schedule << "]\n";
  const double end = t + holds.back().duration;
  std::vector<WallRow> wall;
  const std::vector<Monitor> rows =
      run_bed(bed_case(1.0, run_folder("falling"), schedule.str()), end, "falling", &wall);
  winnow::validation::ValidationTable table("fluidization_falling",
                                            {"velocity", "pressure_drop", "standard_error", "bed_height",
                                             "weight_per_area", "wen_yu_u_mf", "with_walls"});
  double start = 0.0, plateau = 0.0, last_packed = INFINITY, dp1 = NAN, dp2 = NAN;
  int plateau_points = 0;
  for (const Hold& h : holds) {
    const bool packed = h.duration < 0.5;
    const double end_of_hold = start + h.duration;
    const double from = end_of_hold - (packed ? 0.1 : 0.4);
    const PressureDrop dp = window_mean(rows, from, end_of_hold, packed ? 8 : 4),
                       both = balance_mean(rows, wall, from, end_of_hold, packed ? 8 : 4);
    start = end_of_hold;
    std::printf("  falling, U %.2f m/s: %.2f Pa (standard error %.2f), bed height %.2f mm\n", h.velocity, dp.mean,
                dp.standard_error, 1e3 * dp.bed_height);
    table.add({h.velocity, dp.mean, dp.standard_error, dp.bed_height, w, umf, both.mean});
    if (h.velocity >= 1.5 * umf) {
      plateau += both.mean / w;
      ++plateau_points;
    }
    if (packed) {
      EXPECT_LT(dp.mean, last_packed) << h.velocity << " m/s: the packed branch must fall with the velocity";
      EXPECT_LT(dp.mean, w) << h.velocity << " m/s";
      last_packed = dp.mean;
    }
    if (h.velocity == 0.2) dp2 = dp.mean;
    if (h.velocity == 0.1) dp1 = dp.mean;
  }
  const double b = (dp2 / 0.2 - dp1 / 0.1) / (0.2 - 0.1), a = dp1 / 0.1 - b * 0.1;
  const double falling_umf = b > 0.0 ? (-a + std::sqrt(a * a + 4.0 * b * w)) / (2.0 * b) : w / a;
  std::printf("  falling branch: U_mf %.4f m/s from the defluidized packing (Wen & Yu %.4f)\n", falling_umf, umf);
  winnow::validation::ValidationTable("fluidization_falling_umf", {"u_mf", "wen_yu"}).add({falling_umf, umf});
  ASSERT_EQ(plateau_points, 4);
  EXPECT_NEAR(plateau / plateau_points, 1.0, 0.03);
}
