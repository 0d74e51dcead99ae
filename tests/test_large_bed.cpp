// cases/large_bed (issue 15), shortened so that it cannot rot: the paper's
// bed (He et al. 2020, section 3.2) made 16 times narrower on each side by
// its own generator (make_bed.py --tiles 2: 5,184 spheres on a 24 d floor,
// the same depth, height, cells and properties), settled by `winnow dem`
// and fluidized for 20 CFD steps by `winnow run`, as its README runs it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "formats/checkpoint.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSource = WINNOW_SOURCE_DIR;

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& command) { return std::system(command.c_str()); }

std::vector<std::vector<double>> csv_rows(const fs::path& f) {
  std::ifstream in(f);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (std::stringstream s(line); std::getline(s, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Ergun's pressure drop over a packed bed of height L and void fraction e
// (docs/verification-references.md, "Ergun"), Pa.
double ergun(double e, double length, double u, double d, double rho, double mu) {
  return length * (150.0 * mu * u * (1 - e) * (1 - e) / (e * e * e * d * d) + 1.75 * rho * u * u * (1 - e) / (e * e * e * d));
}

}  // namespace

// The committed case files are what the generator writes (so a change to
// one is a change to the other).
TEST(LargeBed, CommittedCaseIsWhatTheGeneratorWrites) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_large_bed_gen_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(run("python3 " + kSource + "/cases/large_bed/make_bed.py --out " + dir.string() + " > /dev/null"), 0);
  for (const char* f : {"settle.toml", "case.toml"})
    EXPECT_EQ(read_text(dir / f), read_text(fs::path(kSource) / "cases/large_bed" / f)) << f;
  // The OpenFOAM side (winnowFoam), file by file, both ways: every file
  // the generator writes is committed as written, and nothing else is.
  const auto files_under = [](const fs::path& root) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(root / "openfoam"))
      if (e.is_regular_file()) out.push_back(fs::relative(e.path(), root).string());
    std::sort(out.begin(), out.end());
    return out;
  };
  const fs::path committed = fs::path(kSource) / "cases/large_bed";
  const auto written = files_under(dir);
  EXPECT_EQ(written, files_under(committed));
  EXPECT_EQ(written.size(), 12u);
  for (const auto& f : written) EXPECT_EQ(read_text(dir / f), read_text(committed / f)) << f;
  EXPECT_NE(read_text(dir / "openfoam/system/blockMeshDict").find("(128 128 64)"), std::string::npos);
  const std::string c = read_text(dir / "settle.toml");
  EXPECT_NE(c.find("count = [288, 288, 16]"), std::string::npos);  // 1,327,104 spheres (Table 1)
  EXPECT_NE(read_text(dir / "case.toml").find("cells = [128, 128, 64]"), std::string::npos);
  fs::remove_all(dir);
}

TEST(LargeBed, NarrowBedSettlesAndStartsToFluidize) {
  const fs::path dir = fs::temp_directory_path() / ("winnow_large_bed_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string winnow = WINNOW_BINARY;
  ASSERT_EQ(run("python3 " + kSource + "/cases/large_bed/make_bed.py --tiles 2 --cfd-steps 20 --out " + dir.string() +
                " > /dev/null"),
            0);
  ASSERT_EQ(run(winnow + " dem " + (dir / "settle.toml").string() + " > " + (dir / "settle.log").string() + " 2>&1"), 0)
      << read_text(dir / "settle.log");
  // The pour comes to rest: the lattice lands at about 0.6 m/s; by 0.25 s
  // the spheres' rms speed is below 1 cm/s (their kinetic energy down by
  // more than 3000 times), and no sphere is faster than 20 cm/s (a rattler
  // on the top surface may still rock).
  const winnow::DemState settled = winnow::read_checkpoint((dir / "settled/checkpoint.wnc").string());
  ASSERT_EQ(settled.particles.size(), 5184u);
  double fastest = 0.0, sum2 = 0.0;
  for (const auto& v : settled.particles.vel) {
    fastest = std::max(fastest, std::sqrt(dot(v, v)));
    sum2 += dot(v, v);
  }
  const double rms = std::sqrt(sum2 / 5184.0);
  EXPECT_LT(rms, 0.01) << "fastest " << fastest;
  EXPECT_LT(fastest, 0.2) << "rms " << rms;
  std::printf("settled: rms speed %.3g m/s, fastest %.3g m/s\n", rms, fastest);

  ASSERT_EQ(run(winnow + " run " + (dir / "case.toml").string() + " --no-plots > " + (dir / "run.log").string() +
                " 2>&1"),
            0)
      << read_text(dir / "run.log");
  const auto rows = csv_rows(dir / "results/monitors.csv");
  ASSERT_EQ(rows.size(), 20u);
  const double floor = 0.096 * 0.096, weight = 5184 * 2700.0 * M_PI / 6.0 * std::pow(0.004, 3) * 9.81 / floor;
  // The bed as the gas first sees it (step 2, after the impulsive start of
  // the inlet has accelerated the gas column): its void fraction from the
  // bed height (95 % of the solids below) and the solid volume.
  const double height = rows[1][2], eps = 1.0 - rows[1][8] / (floor * height);
  // A poured bed of frictional spheres: between random loose (0.55) and
  // random close (0.64) packing, less the looser layer at the box's walls
  // (a 24 d floor) and at the bed's top: solid fraction 0.5-0.64.
  EXPECT_GT(1.0 - eps, 0.50);
  EXPECT_LT(1.0 - eps, 0.64);
  // The drag law below eps = 0.8 is Ergun's (Gidaspow), so the packed bed's
  // pressure drop is Ergun's for its mean void fraction. 5 %: the void
  // fraction varies over the bed's three cell layers and Ergun's
  // (1 − ε)²/ε³ is convex in it, so the mean void fraction's drop is low by
  // about ½ (f''/f) σ² = 58 σ² at ε ≈ 0.45 (2.3 % for a spread σ = 0.02
  // between the layers, the top one looser), with a margin for the bed
  // height's definition (95 % of the solids below it). Measured: +1.0 %
  // here, +1.6 % through winnowFoam (tests/openfoam/check_large_bed.py).
  // The former 15 % let a seventh of the drag go.
  const double dp = rows[1][1], expected = ergun(eps, height, 2.6, 0.004, 1.225, 1.789e-5);
  EXPECT_NEAR(dp / expected, 1.0, 0.05) << "dp " << dp << " Pa, Ergun " << expected << " Pa, eps " << eps;
  // 2.6 m/s is above the Wen-Yu minimum fluidization velocity of these
  // spheres (1.76 m/s): the drag exceeds the bed's weight and it starts to
  // rise.
  EXPECT_GT(rows.back()[1], weight);
  EXPECT_GT(rows.back()[5], 0.0);
  EXPECT_EQ(rows.back()[7], 5184.0);
  EXPECT_TRUE(fs::exists(dir / "results/timing.json"));
  fs::remove_all(dir);
}
