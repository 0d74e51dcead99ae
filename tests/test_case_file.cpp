// Case files: what is accepted, and that bad input is refused with
// file:line:column and the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "dem/dem_system.hpp"
#include "dem/material.hpp"
#include "dem/time_step.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/cfd_case.hpp"
#include "formats/checkpoint.hpp"
#include "formats/placement_check.hpp"
#include "formats/toml_reader.hpp"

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

// A folder of the running test's own: ctest runs the tests of this file
// as parallel processes, which shared one case.toml before (and now and
// then read each other's case).
std::filesystem::path case_folder() {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() / "winnow_case_tests" /
                   (std::string(test->test_suite_name()) + "." + test->name());
  std::filesystem::create_directories(dir);
  return dir;
}

std::string write_case(const std::string& text, const std::string& name = "case.toml") {
  const auto dir = case_folder();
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
  o.output_directory = (case_folder() / "out").string();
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

// valid_case with a floor (a plane across y) in place of its box: walls
// may not cross a periodic axis.
std::string with_floor_across_y() {
  return replace(valid_case, "type = \"box\"\nmaterial = \"glass\"\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.1, 0.1]",
                 "type = \"plane\"\nmaterial = \"glass\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]");
}

TEST(CaseFile, ReadsPeriodicDomain) {
  std::string text = with_floor_across_y();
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

namespace {

// valid_case (18 lines) plus insertions from line 19 on.
const char* sized_insertions = R"([[insertion]]
material = "glass"
size = { distribution = "lognormal", d50 = 1e-3, sigma_g = 1.3, min = 5e-4, max = 2e-3, by = "mass" }
min = [0.01, 0.01, 0.05]
max = [0.09, 0.09, 0.09]
mass_rate = 0.01
[[insertion]]
material = "glass"
size = { distribution = "discrete", diameters = [1e-3, 5e-3], fractions = [0.8, 0.2], by = "number" }
min = [0.01, 0.01, 0.01]
max = [0.09, 0.09, 0.04]
solid_fraction = 0.1
[[insertion]]
material = "glass"
size = { distribution = "uniform", min = 4e-4, max = 1e-3, by = "mass" }
face = { center = [0.05, 0.05, 0.099], normal = [0, 0, -2], u = [1, 0, 0.5], length_u = 0.04, length_v = 0.02 }
velocity = [0.1, 0.0, -1.0]
rate = 500
)";

}  // namespace

// The three kinds of size table and a face: sizes, rates from the mean
// sphere volume, the skin from the largest diameter of any insertion and
// the time step from the smallest.
TEST(CaseFile, ReadsInsertionSizesAndFaces) {
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + sized_insertions));
  ASSERT_EQ(c.settings.insertions.size(), 3u);
  const InsertionSpec& a = c.settings.insertions[0];
  EXPECT_EQ(a.size.kind(), SizeKind::lognormal);
  EXPECT_EQ(a.size.basis(), SizeBasis::mass);
  EXPECT_DOUBLE_EQ(a.size.min_radius(), 2.5e-4);
  EXPECT_DOUBLE_EQ(a.size.max_radius(), 1e-3);
  EXPECT_DOUBLE_EQ(a.mass_rate, 0.01);
  EXPECT_DOUBLE_EQ(a.rate, 0.01 / (2500.0 * a.size.mean_volume()));
  const InsertionSpec& b = c.settings.insertions[1];
  EXPECT_EQ(b.size.kind(), SizeKind::discrete);
  EXPECT_NEAR(b.size.number_fractions()[0], 0.8, 1e-15);
  // Mean volume pi / 6 (0.8 (1 mm)^3 + 0.2 (5 mm)^3) = pi / 6 * 25.8e-9 m^3.
  EXPECT_EQ(b.count, std::llround(0.1 * 0.08 * 0.08 * 0.03 / (3.14159265358979323846 / 6.0 * 25.8e-9)));
  const InsertionSpec& f = c.settings.insertions[2];
  EXPECT_EQ(f.size.kind(), SizeKind::uniform);
  ASSERT_TRUE(f.face.has_value());
  EXPECT_DOUBLE_EQ(f.face->normal.z, -1.0);
  EXPECT_DOUBLE_EQ(f.face->axis_u.x, 1.0);  // projected onto the face
  EXPECT_DOUBLE_EQ(f.face->axis_u.z, 0.0);
  EXPECT_DOUBLE_EQ(f.face->half_u, 0.02);
  EXPECT_DOUBLE_EQ(f.face->half_v, 0.01);
  EXPECT_DOUBLE_EQ(f.rate, 500.0);
  EXPECT_DOUBLE_EQ(c.settings.skin, 0.25 * 5e-3);  // the discrete's 5 mm, not valid_case's 4 mm
  EXPECT_DOUBLE_EQ(c.rayleigh_time, rayleigh_time(c.materials[0], 2e-4));  // the uniform's 0.4 mm
}

// Errors in the new keys name file:line:column, the table and the key.
TEST(CaseFile, InsertionSizeAndFaceErrorsNameLineAndKey) {
  const std::string base = std::string(valid_case) + sized_insertions;
  std::string err = error_of(replace(base, "fractions = [0.8, 0.2]", "fractions = [0.8, 0.1]"));
  EXPECT_NE(err.find("case.toml:27:"), std::string::npos) << err;
  EXPECT_NE(err.find("[[insertion]] #2 size fractions: sum to 0.9;"), std::string::npos) << err;
  err = error_of(replace(base, "velocity = [0.1, 0.0, -1.0]", "velocity = [0.1, 0.0, 1.0]"));
  EXPECT_NE(err.find("case.toml:35:12: [[insertion]] #3 velocity: must have a positive component along the face "
                     "normal (it has -1 m/s)"),
            std::string::npos)
      << err;
  err = error_of(replace(base, "sigma_g = 1.3", "sigma_g = 1.0"));
  EXPECT_NE(err.find("case.toml:21:"), std::string::npos) << err;
  EXPECT_NE(err.find("[[insertion]] #1 size sigma_g: must be > 1"), std::string::npos) << err;
  err = error_of(replace(base, "sigma_g = 1.3", "sigma = 1.3"));
  EXPECT_NE(err.find("missing required key 'sigma_g'"), std::string::npos) << err;
  err = error_of(replace(base, "by = \"mass\" }\nmin", "by = \"mass\", d90 = 1e-3 }\nmin"));
  EXPECT_NE(err.find("case.toml:21:"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key 'd90'"), std::string::npos) << err;
  err = error_of(replace(base, "material = \"glass\"\nsize = { distribution = \"lognormal\"",
                         "material = \"glass\"\nradius = 0.001\nsize = { distribution = \"lognormal\""));
  EXPECT_NE(err.find("case.toml:19:1: [[insertion]] #1: give exactly one of 'radius', 'diameter' or 'size'"),
            std::string::npos)
      << err;
  err = error_of(replace(base, "rate = 500", "count = 500"));
  EXPECT_NE(err.find("case.toml:36:"), std::string::npos) << err;
  EXPECT_NE(err.find("count: a face feeds continuously"), std::string::npos) << err;
  err = error_of(replace(base, "length_v = 0.02", "length_v = 0.0008"));
  EXPECT_NE(err.find("[[insertion]] #3 face length_v: must exceed the largest sphere diameter, 0.001 m"),
            std::string::npos)
      << err;
  err = error_of(replace(base, "face = {", "min = [0.0, 0.0, 0.0]\nface = {"));
  EXPECT_NE(err.find("give one of a box region ('min' and 'max'), a 'cylinder' or a 'face'"), std::string::npos)
      << err;
}

// A cylindrical (annular) insertion region: its keys, the axis normalised,
// solid_fraction from the cylinder's volume pi (R^2 - r^2) L; errors name
// the line, the table and the key.
TEST(CaseFile, ReadsCylindricalInsertionRegions) {
  const std::string cylinder = R"([[insertion]]
material = "glass"
diameter = 0.002
cylinder = { base = [0.05, 0.05, 0.02], axis = [0.0, 0.0, 2.0], length = 0.05, radius = 0.03, inner_radius = 0.01 }
solid_fraction = 0.2
)";
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + cylinder));
  ASSERT_EQ(c.settings.insertions.size(), 1u);
  const InsertionSpec& s = c.settings.insertions[0];
  ASSERT_TRUE(s.cylinder.has_value());
  EXPECT_FALSE(s.face.has_value());
  EXPECT_DOUBLE_EQ(s.cylinder->axis.z, 1.0);
  EXPECT_DOUBLE_EQ(s.cylinder->base.z, 0.02);
  EXPECT_DOUBLE_EQ(s.cylinder->length, 0.05);
  EXPECT_DOUBLE_EQ(s.cylinder->inner_radius, 0.01);
  const double volume = 3.14159265358979323846 * (0.03 * 0.03 - 0.01 * 0.01) * 0.05;
  EXPECT_EQ(s.count, std::llround(0.2 * volume / (3.14159265358979323846 / 6.0 * 8e-9)));
  const std::string base = std::string(valid_case) + cylinder;
  std::string err = error_of(replace(base, "inner_radius = 0.01", "inner_radius = 0.0295"));
  EXPECT_NE(err.find("[[insertion]] #1 cylinder inner_radius: the radius must exceed the inner radius by more than "
                     "the largest sphere diameter, 0.002 m"),
            std::string::npos)
      << err;
  err = error_of(replace(base, "axis = [0.0, 0.0, 2.0]", "axis = [0.0, 0.0, 0.0]"));
  EXPECT_NE(err.find("[[insertion]] #1 cylinder axis"), std::string::npos) << err;
  err = error_of(replace(base, "length = 0.05", "length = 0.001"));
  EXPECT_NE(err.find("cylinder length: must exceed the largest sphere diameter, 0.002 m"), std::string::npos) << err;
  err = error_of(replace(base, "cylinder = {", "min = [0.0, 0.0, 0.0]\ncylinder = {"));
  EXPECT_NE(err.find("give one of a box region ('min' and 'max'), a 'cylinder' or a 'face'"), std::string::npos)
      << err;
  err = error_of(replace(base, "radius = 0.03,", "radius = 0.03, height = 0.1,"));
  EXPECT_NE(err.find("unknown key 'height'"), std::string::npos) << err;
}

// A batch feed: batch = N with its interval; an interval alone, a batch
// through a face and a batch beside a rate are refused with the key.
TEST(CaseFile, ReadsBatchFeeds) {
  const std::string batch = R"([[insertion]]
material = "glass"
diameter = 0.002
min = [0.01, 0.01, 0.05]
max = [0.09, 0.09, 0.09]
batch = 200
interval = 0.05
start = 0.1
)";
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + batch));
  ASSERT_EQ(c.settings.insertions.size(), 1u);
  EXPECT_EQ(c.settings.insertions[0].batch, 200);
  EXPECT_DOUBLE_EQ(c.settings.insertions[0].interval, 0.05);
  EXPECT_EQ(c.settings.insertions[0].count, 0);
  const std::string base = std::string(valid_case) + batch;
  std::string err = error_of(replace(base, "interval = 0.05\n", ""));
  EXPECT_NE(err.find("missing required key 'interval'"), std::string::npos) << err;
  err = error_of(replace(base, "batch = 200\n", "rate = 100\n"));
  EXPECT_NE(err.find("interval: only a batch feed takes an interval"), std::string::npos) << err;
  err = error_of(replace(base, "batch = 200\n", "batch = 200\nrate = 100\n"));
  EXPECT_NE(err.find("give exactly one of count, solid_fraction (fill once at start), rate, mass_rate or batch"),
            std::string::npos)
      << err;
  err = error_of(replace(base, "min = [0.01, 0.01, 0.05]\nmax = [0.09, 0.09, 0.09]",
                         "face = { center = [0.05, 0.05, 0.099], normal = [0, 0, -1], u = [1, 0, 0], length_u = 0.04, "
                         "length_v = 0.02 }\nvelocity = [0.0, 0.0, -1.0]"));
  EXPECT_NE(err.find("batch: a face feeds continuously"), std::string::npos) << err;
}

// [coupling] and [link]: every key read, defaults when absent, bad values
// refused with the line and key.
TEST(CaseFile, ReadsCouplingAndLinkSettings) {
  const DemCase d = read_dem_case(write_case(valid_case));
  EXPECT_EQ(d.coupling.drag.kind, DragLawKind::gidaspow);
  EXPECT_EQ(d.coupling.drag_void_fraction, DragVoidFraction::cell);
  EXPECT_EQ(d.coupling.cell_mode, CellCouplingMode::particle_shares);
  EXPECT_EQ(d.link.listen, "tcp://127.0.0.1:0");
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + R"([coupling]
drag_law = "di_felice"
gidaspow_switch = 0.75
min_void_fraction = 0.35
max_void_fraction = 0.99
drag_void_fraction = "particle"
sampling_ratio = 4.0
truncate_at_walls = false
cell_mode = "sampling_sphere"
support_ratio = 1.5
average_over_substeps = true
[link]
listen = "unix:/tmp/winnow.sock"
timeout = 30.0
max_cells = 1000
)"));
  EXPECT_EQ(c.coupling.drag.kind, DragLawKind::di_felice);
  EXPECT_DOUBLE_EQ(c.coupling.drag.switch_void_fraction, 0.75);
  EXPECT_DOUBLE_EQ(c.coupling.drag.min_void_fraction, 0.35);
  EXPECT_DOUBLE_EQ(c.coupling.drag.max_void_fraction, 0.99);
  EXPECT_EQ(c.coupling.drag_void_fraction, DragVoidFraction::particle);
  EXPECT_DOUBLE_EQ(c.coupling.void_fraction.sampling_ratio, 4.0);
  EXPECT_FALSE(c.coupling.void_fraction.truncate_at_walls);
  EXPECT_EQ(c.coupling.cell_mode, CellCouplingMode::sampling_sphere);
  EXPECT_DOUBLE_EQ(c.coupling.cells.support_ratio, 1.5);
  EXPECT_TRUE(c.coupling.average_over_substeps);
  EXPECT_EQ(c.link.listen, "unix:/tmp/winnow.sock");
  EXPECT_DOUBLE_EQ(c.link.timeout, 30.0);
  EXPECT_EQ(c.link.max_cells, 1000);

  const std::string law = error_of(std::string(valid_case) + "[coupling]\ndrag_law = \"stokes\"\n");
  EXPECT_NE(law.find("case.toml:20:"), std::string::npos) << law;
  EXPECT_NE(law.find("drag_law"), std::string::npos) << law;
  EXPECT_NE(law.find("schiller_naumann"), std::string::npos) << law;  // lists the choices
  const std::string range =
      error_of(std::string(valid_case) + "[coupling]\nmin_void_fraction = 0.5\nmax_void_fraction = 0.4\n");
  EXPECT_NE(range.find("max_void_fraction"), std::string::npos) << range;
  const std::string timeout = error_of(std::string(valid_case) + "[link]\ntimeout = 0\n");
  EXPECT_NE(timeout.find("[link] timeout"), std::string::npos) << timeout;
}

// [cfd]: the grid, gas, time step and boundaries of a coupled case, with
// gravity, end time and output folder shared with the DEM side; bad values
// refused with the line and key.
TEST(CaseFile, ReadsTheCfdTable) {
  const std::string cfd = std::string(valid_case) + R"([cfd]
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.2]
cells = [4, 5, 8]
stretch = [0.0, 0.0, 2.0]
time_step = 1e-4
density = 1.1
viscosity = 2e-5
[cfd.boundary.zmin]
type = "velocity_inlet"
velocity = [0.0, 0.0, 0.5]
[cfd.boundary.zmax]
type = "pressure_outlet"
pressure = 100.0
[cfd.boundary.xmin]
type = "periodic"
[cfd.boundary.xmax]
type = "periodic"
)";
  const std::string path = write_case(cfd);
  EXPECT_TRUE(read_dem_case(path).has_cfd);
  const CfdCase c = read_cfd_case(path);
  EXPECT_EQ(c.grid.nx(), 4);
  EXPECT_EQ(c.grid.nz(), 8);
  EXPECT_DOUBLE_EQ(c.grid.z.back(), 0.2);
  EXPECT_LT(c.grid.z[1] - c.grid.z[0], c.grid.z[4] - c.grid.z[3]);  // clustered towards the ends
  EXPECT_DOUBLE_EQ(c.solver.time_step, 1e-4);
  EXPECT_DOUBLE_EQ(c.fluid.density, 1.1);
  EXPECT_DOUBLE_EQ(c.fluid.gravity.z, -9.81);
  EXPECT_DOUBLE_EQ(c.end_time, 0.01);
  EXPECT_EQ(c.boundaries[4].kind, cfd::BoundaryKind::velocity_inlet);
  EXPECT_DOUBLE_EQ(c.boundaries[4].velocity.z, 0.5);
  EXPECT_EQ(c.boundaries[5].kind, cfd::BoundaryKind::pressure_outlet);
  EXPECT_DOUBLE_EQ(c.boundaries[5].pressure, 100.0);
  EXPECT_EQ(c.boundaries[0].kind, cfd::BoundaryKind::periodic);
  EXPECT_EQ(c.boundaries[2].kind, cfd::BoundaryKind::no_slip);  // not given

  auto cfd_error = [](const std::string& text) {
    try {
      read_cfd_case(write_case(text));
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string type = cfd_error(replace(cfd, "\"pressure_outlet\"", "\"outflow\""));
  EXPECT_NE(type.find("[cfd.boundary.zmax] type"), std::string::npos) << type;
  const std::string unpaired = cfd_error(replace(cfd, "[cfd.boundary.xmax]\ntype = \"periodic\"\n", ""));
  EXPECT_NE(unpaired.find("periodic"), std::string::npos) << unpaired;
  const std::string dt = cfd_error(replace(cfd, "time_step = 1e-4", "time_step = -1"));
  EXPECT_NE(dt.find("[cfd] time_step"), std::string::npos) << dt;
  EXPECT_NE(cfd_error(valid_case).find("no [cfd] table"), std::string::npos);
  // A CFD step that makes the run endless, or no step at all (issue 16).
  const std::string tiny = cfd_error(replace(cfd, "time_step = 1e-4", "time_step = 1e-300"));
  EXPECT_NE(tiny.find("[cfd] time_step: end_time 0.01 s at a time step of 1e-300 s is 1e+298 steps"),
            std::string::npos)
      << tiny;
  const std::string huge = cfd_error(replace(cfd, "time_step = 1e-4", "time_step = 1.0"));
  EXPECT_NE(huge.find("longer than end_time 0.01 s: the run would take no step"), std::string::npos) << huge;
  // A grid no machine holds is refused before it is allocated (issue 16:
  // it ended in std::bad_alloc after 15 s), with the estimate.
  const std::string grid = cfd_error(replace(cfd, "cells = [4, 5, 8]", "cells = [100000, 100000, 100000]"));
  EXPECT_NE(grid.find("[cfd] cells: makes 1e+15 cells, which needs about 1.5e+09 GB of memory"), std::string::npos)
      << grid;
  EXPECT_NE(grid.find("more than this machine's"), std::string::npos) << grid;
}

// So is a lattice of 10^15 spheres (at about 1.9 kB a sphere, as measured
// on the large bed: docs/performance.md).
TEST(CaseFile, CasesLargerThanThisMachineAreRefusedBeforeAllocating) {
  std::string text = valid_case;
  text += "[[lattice]]\nmaterial = \"glass\"\ndiameter = 0.001\ncount = [100000, 100000, 100000]\n"
          "spacing = 0.002\norigin = [0.01, 0.01, 0.01]\n";
  const std::string err = error_of(text);
  EXPECT_NE(err.find("[[lattice]] #1 count: makes 1e+15 spheres in all, which needs about 1.9e+09 GB"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("more than this machine's"), std::string::npos) << err;
}

// Steps that overflow the step count or never happen are refused before
// the run, naming the key that set the step (issue 16: a run of 1e-300 s
// steps printed -9223372036854775808 steps and ended "done: 0 steps").
TEST(CaseFile, EndlessOrEmptyRunsAreRefusedWithTheStepTheyImply) {
  const std::string given = error_of(replace(valid_case, "end_time = 0.01", "end_time = 0.01\ntime_step = 1e-300"));
  EXPECT_NE(given.find("case.toml:3:"), std::string::npos) << given;
  EXPECT_NE(given.find("[simulation] time_step: end_time 0.01 s at a time step of 1e-300 s is 1e+298 steps"),
            std::string::npos)
      << given;
  // The automatic step from absurd particles or materials: the message
  // says what sets it.
  const std::string small = error_of(replace(valid_case, "radius = 0.002", "radius = 1e-300"));
  EXPECT_NE(small.find("[simulation]: end_time 0.01 s at a time step of"), std::string::npos) << small;
  EXPECT_NE(small.find("Rayleigh time"), std::string::npos) << small;
  EXPECT_NE(small.find("radius or diameter"), std::string::npos) << small;
  const std::string stiff = error_of(replace(valid_case, "young_modulus = 1e7", "young_modulus = 1e300"));
  EXPECT_NE(stiff.find("would never finish"), std::string::npos) << stiff;
  const std::string soft = error_of(replace(valid_case, "young_modulus = 1e7", "young_modulus = 1e-300"));
  EXPECT_NE(soft.find("longer than end_time 0.01 s: the run would take no step"), std::string::npos) << soft;
  EXPECT_NE(soft.find("young_modulus"), std::string::npos) << soft;
  EXPECT_EQ(error_of(valid_case), "");
}

// [[particles]] checkpoint: a settled bed's spheres start a new case (at
// t = 0, this case's densities, new ids); a missing file or a material the
// case lacks is refused naming the key.
TEST(CaseFile, ParticlesFromACheckpointKeepPositionsSizesAndMaterials) {
  HostParticles p;
  p.add({0.05, 0.05, 0.01}, {0.1, 0.0, 0.0}, 0.002, 1000.0, 0, 40);
  p.add({0.05, 0.06, 0.01}, {0.0, 0.0, -0.2}, 0.003, 1000.0, 0, 41);
  p.omega[1] = {1.0, 2.0, 3.0};
  Material m;
  m.young_modulus = 1e7;
  m.poisson_ratio = 0.3;
  m.density = 1000.0;
  DemSettings settings;
  settings.time_step = 1e-5;
  settings.skin = 0.001;
  DemSystem sys(p, {}, {m, m, m, m}, {}, settings);
  write_checkpoint((case_folder() / "settled.wnc").string(), sys.save());
  const std::string text = replace(valid_case,
                                   "material = \"glass\"\nradius = 0.002\npositions = [[0.05, 0.05, 0.05], [0.05, "
                                   "0.05, 0.06]]",
                                   "checkpoint = \"settled.wnc\"");
  const DemCase c = read_dem_case(write_case(text));
  ASSERT_EQ(c.particles.size(), 2u);
  const std::size_t k = c.particles.radius[0] == 0.003 ? 0 : 1;  // the checkpoint holds them sorted
  EXPECT_EQ(c.particles.pos[k].y, 0.06);
  EXPECT_EQ(c.particles.radius[k], 0.003);
  EXPECT_EQ(c.particles.vel[k].z, -0.2);
  EXPECT_EQ(c.particles.omega[k].z, 3.0);
  EXPECT_NEAR(c.particles.mass[k], 2500.0 * 4.0 / 3.0 * M_PI * 0.003 * 0.003 * 0.003, 1e-15);  // this case's glass
  EXPECT_EQ(c.particles.id[0] + c.particles.id[1], 1);  // new ids 0 and 1
  const DemCase rest = read_dem_case(write_case(text + "keep_velocities = false\n"));
  EXPECT_EQ(rest.particles.vel[k].z, 0.0);
  EXPECT_EQ(rest.particles.omega[k].z, 0.0);

  const std::string missing = error_of(replace(text, "settled.wnc", "nowhere.wnc"));
  EXPECT_NE(missing.find("[[particles]] #1"), std::string::npos) << missing;
  EXPECT_NE(missing.find("checkpoint"), std::string::npos) << missing;
  EXPECT_NE(missing.find("nowhere.wnc"), std::string::npos) << missing;
  p.material[1] = 3;  // the fourth material: this case has one
  write_checkpoint((case_folder() / "settled.wnc").string(), DemSystem(p, {}, {m, m, m, m}, {}, settings).save());
  const std::string material = error_of(text);
  EXPECT_NE(material.find("material #3"), std::string::npos) << material;
  EXPECT_NE(error_of(text + "radius = 0.002\n").find("radius"), std::string::npos);  // not with checkpoint
}

// A misspelled key: the missing required key names the key that was
// probably meant, and the unknown key the known one it resembles (issue 16).
TEST(CaseFile, MisspelledKeysNameTheKeyTheyResemble) {
  const std::string required = error_of(replace(valid_case, "density = 2500.0", "densty = 2500.0"));
  EXPECT_NE(required.find("missing required key 'density' (is 'densty' at"), std::string::npos) << required;
  EXPECT_NE(required.find("meant to be 'density'?)"), std::string::npos) << required;
  const std::string optional = error_of(replace(valid_case, "friction = 0.3", "friction = 0.3\nroling_friction = 0.1"));
  EXPECT_NE(optional.find("unknown key 'roling_friction' (did you mean 'rolling_friction'?"), std::string::npos)
      << optional;
  const std::string unlike = error_of(std::string(valid_case) + "colour = \"red\"\n");
  EXPECT_NE(unlike.find("unknown key 'colour' (see docs/case-file.md"), std::string::npos) << unlike;
}

// The docs forbid walls across a periodic axis; they are refused naming the
// wall and the axis (issue 16: a box in an x-periodic domain ran silently).
TEST(CaseFile, WallsAcrossAPeriodicAxisAreRefused) {
  const std::string domain = "[domain]\nperiodic = [\"x\"]\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.1, 0.1]\n";
  const std::string box = error_of(std::string(valid_case) + domain);
  EXPECT_NE(box.find("[[wall]] #1 type: this box crosses the periodic x axis"), std::string::npos) << box;
  EXPECT_EQ(error_of(with_floor_across_y() + domain), "");  // a floor along the axis is fine
  const std::string tilted = error_of(replace(with_floor_across_y(), "normal = [0.0, 1.0, 0.0]",
                                              "normal = [0.1, 1.0, 0.0]") + domain);
  EXPECT_NE(tilted.find("this plane crosses the periodic x axis"), std::string::npos) << tilted;
}

// Particles that start where the walls do not hold them are counted per
// [[wall]] and named (issue 16: a lattice wholly outside the box ran without
// a word): 8 of a lattice of 8 outside the box, 2 inside a solid box, 1
// radially outside a cylinder it belongs in; the case as given has none.
TEST(CaseFile, ParticlesOutsideTheirWallsAreCountedPerWall) {
  EXPECT_TRUE(placement_warnings(read_dem_case(write_case(valid_case))).empty());
  std::string text = valid_case;
  text += R"([[lattice]]
material = "glass"
diameter = 0.004
count = [2, 2, 2]
spacing = 0.005
origin = [0.2, 0.2, 0.2]
[[wall]]
type = "solid_box"
material = "glass"
min = [0.04, 0.04, 0.04]
max = [0.07, 0.07, 0.07]
[[wall]]
type = "cylinder"
material = "glass"
center = [0.05, 0.05, 0.05]
axis = [0.0, 0.0, 1.0]
radius = 0.0505
)";
  const std::vector<std::string> lines = placement_warnings(read_dem_case(write_case(text)));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0].find("8 of 10 particles start outside the box of [[wall]] #1 (the first, id 2, at (0.2, 0.2, 0.2)"),
            std::string::npos)
      << lines[0];
  EXPECT_NE(lines[1].find("2 of 10 particles start inside the solid box of [[wall]] #2"), std::string::npos) << lines[1];
  // The lattice's corner nearest the axis is 0.2121 m from it, the farthest
  // 0.2192 m: all 8 lie outside the 0.0505 m cylinder.
  EXPECT_NE(lines[2].find("8 of 10 particles start outside the cylinder of [[wall]] #3"), std::string::npos) << lines[2];
}

// [[pair]] normal_model = "linear": the pair's stiffness is read, the
// automatic step resolves the contact (a fifth of a tenth of pi sqrt(m*/k)
// of the lightest spheres, here two of the case's 2 mm radius: m* = m/2),
// a step the user sets longer than a tenth is refused, and the stiffness
// is neither missing nor given without the model.
TEST(CaseFile, ReadsLinearSpringDashpotPairs) {
  const std::string pair = "[[pair]]\nmaterials = [\"glass\", \"glass\"]\nnormal_model = \"linear\"\n"
                           "normal_stiffness = 5000.0\n";
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + pair));
  ASSERT_EQ(c.overrides.size(), 1u);
  ASSERT_TRUE(c.overrides[0].linear_stiffness.has_value());
  EXPECT_DOUBLE_EQ(*c.overrides[0].linear_stiffness, 5000.0);
  const double m = 2500.0 * 4.0 / 3.0 * 3.14159265358979323846 * 8e-9;
  const double contact = linear_contact_duration(5000.0, 0.5 * m);
  ASSERT_LT(0.02 * contact, default_rayleigh_fraction * c.rayleigh_time) << "the test needs the linear limit to bind";
  EXPECT_NEAR(c.settings.time_step, default_rayleigh_fraction * 0.1 * contact, 1e-12 * contact);
  const std::vector<PairProperties> table = pair_table(c.materials, c.overrides);
  EXPECT_EQ(table[0].normal_model, NormalModel::linear);
  EXPECT_DOUBLE_EQ(table[0].normal_stiffness, 5000.0);
  EXPECT_DOUBLE_EQ(table[0].tangential_stiffness, 5000.0 * 2.0 / 7.0);

  const std::string too_long = error_of(replace(std::string(valid_case) + pair, "end_time = 0.01",
                                                fmt::format("end_time = 0.01\ntime_step = {:g}", 0.2 * contact)));
  EXPECT_NE(too_long.find("[simulation] time_step"), std::string::npos) << too_long;
  EXPECT_NE(too_long.find("more than a tenth of the shortest linear contact"), std::string::npos) << too_long;
  EXPECT_NE(too_long.find("[[pair]] #1"), std::string::npos) << too_long;

  const std::string missing = error_of(std::string(valid_case) + replace(pair, "normal_stiffness = 5000.0\n", ""));
  EXPECT_NE(missing.find("normal_model"), std::string::npos) << missing;
  EXPECT_NE(missing.find("needs normal_stiffness"), std::string::npos) << missing;
  const std::string stray = error_of(std::string(valid_case) + replace(pair, "normal_model = \"linear\"\n", ""));
  EXPECT_NE(stray.find("normal_stiffness"), std::string::npos) << stray;
  EXPECT_NE(stray.find("is the linear model's"), std::string::npos) << stray;
  const std::string bad = error_of(std::string(valid_case) + replace(pair, "\"linear\"", "\"hooke\""));
  EXPECT_NE(bad.find("normal_model"), std::string::npos) << bad;
  EXPECT_NE(error_of(std::string(valid_case) + replace(pair, "5000.0", "-1.0")).find("normal_stiffness"),
            std::string::npos);
}

// A [[pair]]'s tangential, rolling and cohesion sub-models
// (docs/case-file.md, [[pair]]): read into the pair's override and its
// table entry; JKR needs its surface energy, refuses the linear law, and a
// breaking gap the skin does not cover; each refusal names the key.
TEST(CaseFile, ReadsContactSubModelsPerPair) {
  const std::string pair = "[[pair]]\nmaterials = [\"glass\", \"glass\"]\ntangential_model = \"none\"\n"
                           "rolling_resistance = \"elastic_plastic\"\ncohesion = \"jkr\"\nsurface_energy = 0.05\n";
  const DemCase c = read_dem_case(write_case(std::string(valid_case) + pair));
  ASSERT_EQ(c.overrides.size(), 1u);
  EXPECT_EQ(c.settings.contact.rolling, RollingModel::none);  // the case's default is unchanged
  const std::vector<PairProperties> table = pair_table(c.materials, c.overrides, c.settings.contact.rolling);
  EXPECT_EQ(table[0].tangential_model, TangentialModel::none);
  EXPECT_EQ(table[0].rolling_model, RollingModel::elastic_plastic);
  EXPECT_EQ(table[0].cohesion, CohesionModel::jkr);
  EXPECT_DOUBLE_EQ(table[0].surface_energy, 0.05);
  EXPECT_TRUE(uses_rolling_springs(c.overrides, c.settings.contact.rolling));

  auto expect_error = [&](const std::string& text, const std::string& key, const std::string& says) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(says), std::string::npos) << e;
  };
  const std::string base = std::string(valid_case);
  expect_error(base + replace(pair, "surface_energy = 0.05\n", ""), "cohesion", "needs surface_energy");
  expect_error(base + replace(pair, "cohesion = \"jkr\"\n", ""), "surface_energy", "is JKR cohesion's");
  expect_error(base + replace(pair, "0.05", "-1.0"), "surface_energy", "");
  expect_error(base + replace(pair, "\"none\"", "\"coulomb\""), "tangential_model", "");
  expect_error(base + replace(pair, "\"elastic_plastic\"", "\"cdt\""), "rolling_resistance", "");
  expect_error(base + replace(pair, "\"jkr\"", "\"sjkr\""), "cohesion", "");
  expect_error(base + pair + "normal_model = \"linear\"\nnormal_stiffness = 5000.0\n", "cohesion",
               "cannot be combined with normal_model = \"linear\"");
  // gamma 1e5 J/m^2 on spheres of 2 mm breaks at a gap of 22 mm, beyond a skin of 0.1 mm.
  expect_error(base + replace(pair, "0.05", "1e5") + "[neighbor]\nskin = 1e-4\n", "[[pair]] #1 cohesion",
               "not less than the neighbour skin");
}

// [contact] rolling_limit_force (docs/case-file.md): the normal force in the
// rolling limit, the whole normal force by default and with "normal", its
// elastic part with "elastic"; another word is refused naming the key and
// the words it takes.
TEST(CaseFile, ReadsTheRollingLimitForce) {
  const std::string base = std::string(valid_case) + "[contact]\nrolling_resistance = \"constant_torque\"\n";
  EXPECT_FALSE(read_dem_case(write_case(base)).settings.contact.rolling_limit_elastic);
  EXPECT_FALSE(
      read_dem_case(write_case(base + "rolling_limit_force = \"normal\"\n")).settings.contact.rolling_limit_elastic);
  EXPECT_TRUE(
      read_dem_case(write_case(base + "rolling_limit_force = \"elastic\"\n")).settings.contact.rolling_limit_elastic);
  const std::string bad = error_of(base + "rolling_limit_force = \"cdt\"\n");
  const std::string line = ":" + std::to_string(std::count(base.begin(), base.end(), '\n') + 1) + ":";
  EXPECT_NE(bad.find("case.toml" + line), std::string::npos) << bad;
  EXPECT_NE(bad.find("[contact] rolling_limit_force"), std::string::npos) << bad;
  EXPECT_NE(bad.find("\"normal\", \"elastic\""), std::string::npos) << bad;
}
