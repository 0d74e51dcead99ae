// Case files: what is accepted, and that bad input is refused with
// file:line:column and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "dem/time_step.hpp"
#include "io/case_file.hpp"
#include "io/dem_run.hpp"
#include "io/toml_reader.hpp"

using namespace winnow;

namespace {

const char* valid_case = R"([simulation]
end_time = 0.01
[[material]]
name = "glass"
young_modulus = 1e7
poisson_ratio = 0.3
density = 2500.0
restitution = 0.9
friction = 0.3
[[wall]]
type = "box"
material = "glass"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
[[particles]]
material = "glass"
radius = 0.002
positions = [[0.05, 0.05, 0.05], [0.05, 0.05, 0.06]]
)";

std::string write_case(const std::string& text, const std::string& name = "case.toml") {
  const auto dir = std::filesystem::temp_directory_path() / "winnow_case_tests";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

// The error message of reading `text`, or "" if it was accepted.
std::string error_of(const std::string& text) {
  try {
    read_dem_case(write_case(text));
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST(CaseFile, ReadsAValidCase) {
  const DemCase c = read_dem_case(write_case(valid_case));
  EXPECT_EQ(c.particles.size(), 2u);
  EXPECT_EQ(c.walls.size(), 6u);  // a box is six planes
  EXPECT_DOUBLE_EQ(c.end_time, 0.01);
  EXPECT_NEAR(c.settings.time_step, default_rayleigh_fraction * c.rayleigh_time, 1e-15);
  EXPECT_DOUBLE_EQ(c.settings.skin, 0.25 * 0.004);
  EXPECT_EQ(c.settings.contact.rolling, RollingModel::none);
  EXPECT_FALSE(c.settings.contact.allow_attraction);
  const double m = 2500.0 * 4.0 / 3.0 * 3.14159265358979323846 * 8e-9;
  EXPECT_NEAR(c.particles.mass[0], m, 1e-12 * m);
}

TEST(CaseFile, UnknownKeyIsRefusedWithFileLineAndKey) {
  const std::string err = error_of(replace(valid_case, "friction = 0.3", "friction = 0.3\nfriciton = 0.2"));
  EXPECT_NE(err.find("case.toml:10:1"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key 'friciton'"), std::string::npos) << err;
  EXPECT_NE(err.find("[[material]] #1"), std::string::npos) << err;
}

TEST(CaseFile, BadValueIsRefusedWithLineKeyAndReason) {
  const std::string err = error_of(replace(valid_case, "density = 2500.0", "density = -2500.0"));
  EXPECT_NE(err.find("case.toml:7:11"), std::string::npos) << err;
  EXPECT_NE(err.find("density"), std::string::npos) << err;
  EXPECT_NE(err.find("must be > 0"), std::string::npos) << err;
  EXPECT_NE(error_of(replace(valid_case, "restitution = 0.9", "restitution = 1.5")).find("between 0 and 1"),
            std::string::npos);
  EXPECT_NE(error_of(replace(valid_case, "poisson_ratio = 0.3", "poisson_ratio = \"0.3\"")).find("must be a number"),
            std::string::npos);
}

TEST(CaseFile, MissingOrUnknownReferencesAreRefused) {
  std::string err = error_of(replace(valid_case, "end_time = 0.01\n", ""));
  EXPECT_NE(err.find("missing required key 'end_time'"), std::string::npos) << err;
  err = error_of(replace(valid_case, "material = \"glass\"\nradius", "material = \"steel\"\nradius"));
  EXPECT_NE(err.find("no [[material]] named \"steel\""), std::string::npos) << err;
  EXPECT_NE(err.find("case.toml:16:"), std::string::npos) << err;
  err = error_of(replace(valid_case, "type = \"box\"", "type = \"cube\""));
  EXPECT_NE(err.find("expected one of"), std::string::npos) << err;
  err = error_of(replace(valid_case, "[simulation]", "[simulation"));
  EXPECT_NE(err.find("TOML syntax error"), std::string::npos) << err;
  EXPECT_NE(err.find("case.toml:1:"), std::string::npos) << err;
}

TEST(CaseFile, OverlappingLatticeIsRefused) {
  std::string text = valid_case;
  text += "[[lattice]]\nmaterial = \"glass\"\ndiameter = 0.004\ncount = [2, 2, 2]\nspacing = 0.0039\norigin = [0.01, 0.01, 0.01]\n";
  const std::string err = error_of(text);
  EXPECT_NE(err.find("spacing"), std::string::npos) << err;
  EXPECT_NE(err.find("overlapping"), std::string::npos) << err;
}

// A user time step above the Rayleigh time of the smallest particle is
// refused, and the message names both numbers.
TEST(CaseFile, TimeStepAboveRayleighLimitIsRefusedNamingBothNumbers) {
  Material glass;
  glass.young_modulus = 1e7;
  glass.poisson_ratio = 0.3;
  glass.density = 2500.0;
  const double tr = rayleigh_time(glass, 0.002);
  // T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)).
  const double expected = 3.14159265358979323846 * 0.002 * std::sqrt(2500.0 / (1e7 / 2.6)) / (0.1631 * 0.3 + 0.8766);
  EXPECT_NEAR(tr, expected, 1e-12 * expected);
  const std::string err = error_of(replace(valid_case, "end_time = 0.01", "end_time = 0.01\ntime_step = 1e-3"));
  EXPECT_NE(err.find("time_step = 0.001 s"), std::string::npos) << err;
  EXPECT_NE(err.find(fmt::format("{:.4g} s", tr)), std::string::npos) << err;
  EXPECT_NE(err.find("case.toml:3:"), std::string::npos) << err;
  // Below the limit it is taken as given.
  const DemCase ok = read_dem_case(write_case(replace(valid_case, "end_time = 0.01", "end_time = 0.01\ntime_step = 1e-5")));
  EXPECT_DOUBLE_EQ(ok.settings.time_step, 1e-5);
}

// Spheres created inside each other are refused before the run starts.
TEST(CaseFile, CoincidentParticlesAreRefusedBeforeTheRun) {
  const std::string text = replace(valid_case, "[0.05, 0.05, 0.06]]", "[0.05, 0.05, 0.0505]]");
  const DemCase c = read_dem_case(write_case(text));
  RunOptions o;
  o.output_directory = (std::filesystem::temp_directory_path() / "winnow_case_tests" / "out").string();
  try {
    run_dem_case(c, o, stdout);
    FAIL() << "an overlap of 87% of the diameter was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("start overlapping by 87%"), std::string::npos) << e.what();
  }
}

TEST(CaseFile, ReadsCylinderWalls) {
  std::string text = valid_case;
  text += "[[wall]]\ntype = \"cylinder\"\nmaterial = \"glass\"\ncenter = [0.05, 0.05, 0.0]\naxis = [0, 0, 2]\n"
          "radius = 0.04\nlength = 0.1\nside = \"outside\"\n";
  const DemCase c = read_dem_case(write_case(text));
  ASSERT_EQ(c.walls.size(), 7u);
  const Wall& w = c.walls.back();
  EXPECT_EQ(w.kind, WallKind::cylinder);
  EXPECT_DOUBLE_EQ(w.normal.z, 1.0);
  EXPECT_DOUBLE_EQ(w.radius, 0.04);
  EXPECT_DOUBLE_EQ(w.half_length, 0.05);
  EXPECT_FALSE(w.inside);
  const std::string err = error_of(replace(text, "side = \"outside\"", "side = \"out\""));
  EXPECT_NE(err.find("side: unknown value \"out\""), std::string::npos) << err;
}

TEST(CaseFile, ReadsPeriodicDomain) {
  std::string text = valid_case;
  text += "[domain]\nperiodic = [\"x\", \"z\"]\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.1, 0.2]\n";
  const DemCase c = read_dem_case(write_case(text));
  EXPECT_TRUE(c.settings.periodic.periodic[0]);
  EXPECT_FALSE(c.settings.periodic.periodic[1]);
  EXPECT_TRUE(c.settings.periodic.periodic[2]);
  EXPECT_DOUBLE_EQ(c.settings.periodic.hi.z, 0.2);
  std::string err = error_of(replace(text, "[\"x\", \"z\"]", "[\"x\", \"w\"]"));
  EXPECT_NE(err.find("unknown axis \"w\""), std::string::npos) << err;
  err = error_of(replace(text, "max = [0.1, 0.1, 0.2]", "max = [0.1, 0.1, -0.1]"));
  EXPECT_NE(err.find("periodic z axis"), std::string::npos) << err;
}
