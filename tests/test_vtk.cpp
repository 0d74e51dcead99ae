// VTK output: the .vtp holds what its header says, byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem_test_support.hpp"
#include "formats/frame_writer.hpp"
#include "formats/vtk_writer.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Reads the appended block at `offset` as n values of T.
template <class T>
std::vector<T> appended_block(const std::string& file, std::size_t offset) {
  const std::size_t start = file.find("<AppendedData encoding=\"raw\">\n_") + std::strlen("<AppendedData encoding=\"raw\">\n_");
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, file.data() + start + offset, sizeof(bytes));
  std::vector<T> out(bytes / sizeof(T));
  std::memcpy(out.data(), file.data() + start + offset + sizeof(bytes), bytes);
  return out;
}

std::size_t offset_of(const std::string& file, const std::string& name) {
  const std::size_t at = file.find("Name=\"" + name + "\"");
  EXPECT_NE(at, std::string::npos) << name;
  const std::size_t o = file.find("offset=\"", at) + 8;
  return std::stoull(file.substr(o));
}

}  // namespace

TEST(Vtk, ParticlesRoundTripThroughAppendedData) {
  HostParticles p;
  p.add({1, 2, 3}, {0.1, 0.2, 0.3}, 0.5, 1000.0, 2, 7);
  p.add({4, 5, 6}, {-1, 0, 1}, 0.25, 1000.0, 1, 3);
  p.force[1] = {9, 8, 7};
  const auto dir = std::filesystem::temp_directory_path() / "winnow_vtk_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "p.vtp").string();
  write_particles_vtp(path, p);
  const std::string f = slurp(path);
  EXPECT_NE(f.find("NumberOfPoints=\"2\""), std::string::npos);
  for (const char* name : {"id", "type", "radius", "velocity", "angular_velocity", "force", "position"})
    EXPECT_NE(f.find(std::string("Name=\"") + name + "\""), std::string::npos) << name;
  EXPECT_EQ(appended_block<std::int64_t>(f, offset_of(f, "id")), (std::vector<std::int64_t>{7, 3}));
  EXPECT_EQ(appended_block<int>(f, offset_of(f, "type")), (std::vector<int>{2, 1}));
  EXPECT_EQ(appended_block<double>(f, offset_of(f, "radius")), (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(appended_block<double>(f, offset_of(f, "position")), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(appended_block<double>(f, offset_of(f, "force")), (std::vector<double>{0, 0, 0, 9, 8, 7}));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  PvdSeries series((dir / "p.pvd").string());
  series.add(0.0, "a.vtp");
  series.add(0.5, "b.vtp");
  const std::string pvd = slurp((dir / "p.pvd").string());
  EXPECT_NE(pvd.find("timestep=\"0\" group=\"\" part=\"0\" file=\"a.vtp\""), std::string::npos) << pvd;
  EXPECT_NE(pvd.find("timestep=\"0.5\" group=\"\" part=\"0\" file=\"b.vtp\""), std::string::npos) << pvd;
}

// Fluid fields: the .vtr's extent, coordinates and cell data are what was
// given, in x-fastest cell order; a field of the wrong size is refused.
TEST(Vtk, RectilinearGridHoldsCoordinatesAndCellData) {
  const std::string path = (std::filesystem::temp_directory_path() / "winnow_test_grid.vtr").string();
  const std::vector<double> x{0.0, 0.1, 0.3}, y{0.0, 1.0}, z{0.0, 0.5, 1.0, 2.0};
  std::vector<CellField> fields(2);
  fields[0] = {"pressure", 1, {}};
  fields[1] = {"velocity", 3, {}};
  for (int c = 0; c < 6; ++c) {
    fields[0].values.push_back(100.0 + c);
    for (int d = 0; d < 3; ++d) fields[1].values.push_back(c + 0.1 * d);
  }
  write_rectilinear_vtr(path, x, y, z, fields);
  const std::string file = slurp(path);
  EXPECT_NE(file.find("<RectilinearGrid WholeExtent=\"0 2 0 1 0 3\">"), std::string::npos);
  EXPECT_EQ(appended_block<double>(file, offset_of(file, "pressure")), fields[0].values);
  EXPECT_EQ(appended_block<double>(file, offset_of(file, "velocity")), fields[1].values);
  EXPECT_EQ(appended_block<double>(file, offset_of(file, "x")), x);
  EXPECT_EQ(appended_block<double>(file, offset_of(file, "z")), z);
  fields[0].values.pop_back();
  EXPECT_THROW(write_rectilinear_vtr(path, x, y, z, fields), std::invalid_argument);
}

// A run's frames are streamed column by column from the system's arrays
// (issue 15: no host copy of the particles): the file is byte for byte the
// one written from the particles sorted by id, for particles whose memory
// order the neighbour list has shuffled and whose ids have gaps.
TEST(Vtk, StreamedFrameIsTheFileOfTheParticlesById) {
  Scene s = lattice_in_a_box(6, 5, 0.05);
  DemSystem sys = s.make();
  sys.run(300);
  sys.remove_particles({3, 40, 41, 150});
  sys.run(50);
  const std::vector<std::int64_t> ids = sys.particles().id.to_host();
  ASSERT_FALSE(std::is_sorted(ids.begin(), ids.end())) << "the memory order should differ from the id order";
  ASSERT_EQ(ids.size(), 6u * 6u * 6u - 4u);
  const auto dir = std::filesystem::temp_directory_path() / "winnow_vtk_frame_test";
  std::filesystem::remove_all(dir);
  FrameWriter frames(dir.string(), 0.0);
  frames.write(sys);
  const std::string by_id = (dir / "by_id.vtp").string();
  write_particles_vtp(by_id, sys.particles_by_id());
  const std::string streamed = slurp((dir / "particles_000000.vtp").string());
  EXPECT_GT(streamed.size(), 212u * 100u);
  EXPECT_TRUE(streamed == slurp(by_id));
}
