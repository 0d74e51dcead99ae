#include "formats/stl_reader.hpp"

#include <fmt/format.h>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "dem/rigid_motion.hpp"

namespace winnow {

namespace {

// The largest STL file read: 2 GiB is 43 million triangles in binary,
// far beyond any wall a DEM run resolves; a device (/dev/zero) or a FIFO
// has no size and is refused before it is read.
constexpr std::uintmax_t kMaxStlBytes = std::uintmax_t(2) << 30;

std::string slurp(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw StlError(fmt::format("{}: cannot open the STL file: {}", path, ec ? ec.message() : "no such file"));
  if (!std::filesystem::is_regular_file(status))
    throw StlError(fmt::format("{}: not a regular file (a device, a FIFO or a folder cannot be an STL file)", path));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw StlError(fmt::format("{}: cannot read the STL file's size: {}", path, ec.message()));
  if (size > kMaxStlBytes)
    throw StlError(fmt::format("{}: {} bytes, more than the {} an STL file may have here (43 million binary "
                               "triangles): coarsen the surface",
                               path, size, kMaxStlBytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StlError(fmt::format("{}: cannot open the STL file: {}", path, std::strerror(errno)));
  std::string data(size, '\0');
  if (!in.read(data.data(), std::streamsize(size)))
    throw StlError(fmt::format("{}: could not read its {} bytes: {}", path, size, std::strerror(errno)));
  return data;
}

bool looks_binary(const std::string& data) {
  if (data.size() < 84) return false;
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);  // little-endian hosts only, as everywhere in Winnow
  return data.size() == 84 + 50 * std::uint64_t(n);
}

std::vector<Vec3> parse_binary(const std::string& data) {
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  std::vector<Vec3> v;
  v.reserve(3 * std::size_t(n));
  for (std::uint32_t t = 0; t < n; ++t) {
    float f[12];  // normal, then three vertices
    std::memcpy(f, data.data() + 84 + 50 * std::size_t(t), sizeof f);
    for (int k = 1; k <= 3; ++k) v.push_back({f[3 * k], f[3 * k + 1], f[3 * k + 2]});
  }
  return v;
}

std::vector<Vec3> parse_ascii(const std::string& data, const std::string& path) {
  std::istringstream in(data);
  std::string line;
  std::vector<Vec3> v;
  long line_no = 0, in_facet = 0;
  bool solid = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string word;
    if (!(words >> word)) continue;
    const auto fail = [&](const std::string& what) {
      throw StlError(fmt::format("{}:{}: {} (an ASCII STL facet is 'facet normal', 'outer loop', three "
                                 "'vertex x y z' lines, 'endloop', 'endfacet')", path, line_no, what));
    };
    if (!solid) {
      if (word != "solid") fail("expected 'solid' at the start of an ASCII STL file (or a binary STL of the right size)");
      solid = true;
    } else if (word == "vertex") {
      Vec3 p;
      if (!(words >> p.x >> p.y >> p.z)) fail("a vertex needs three numbers");
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) fail("vertex coordinate is not finite");
      if (++in_facet > 3) fail("more than three vertices in a facet");
      v.push_back(p);
    } else if (word == "endfacet") {
      if (in_facet != 3) fail(fmt::format("facet has {} vertices, not 3", in_facet));
      in_facet = 0;
    } else if (word == "endsolid") {
      solid = false;
    } else if (word != "facet" && word != "outer" && word != "endloop") {
      fail(fmt::format("unexpected '{}'", word));
    }
  }
  if (in_facet != 0) throw StlError(fmt::format("{}: the file ends inside a facet (truncated?)", path));
  return v;
}

void apply(std::vector<Vec3>& v, const StlTransform& t) {
  const double len = norm(t.rotation_axis);
  if (t.rotation_degrees != 0.0 && !(len > 0.0)) throw StlError("the STL rotation axis must not be zero");
  const Mat3 r = t.rotation_degrees != 0.0 ? rotation_matrix((1.0 / len) * t.rotation_axis, t.rotation_degrees * M_PI / 180.0)
                                           : Mat3{};
  for (Vec3& p : v) p = r * Vec3{t.scale.x * p.x, t.scale.y * p.y, t.scale.z * p.z} + t.translation;
}

}  // namespace

std::vector<Vec3> read_stl(const std::string& path, const StlTransform& transform) {
  const std::string data = slurp(path);
  const bool binary = looks_binary(data);
  if (!binary && data.compare(0, 5, "solid") != 0) {
    std::uint32_t n = 0;
    if (data.size() >= 84) std::memcpy(&n, data.data() + 80, 4);
    throw StlError(fmt::format("{}: not an STL file: it does not start with 'solid' (ASCII), and a binary STL "
                               "declaring {} triangles would be {} bytes, not {} (truncated?)",
                               path, n, 84 + 50 * std::uint64_t(n), data.size()));
  }
  std::vector<Vec3> v = binary ? parse_binary(data) : parse_ascii(data, path);
  if (v.empty()) throw StlError(fmt::format("{}: the STL file has no triangles", path));
  for (const Vec3& p : v)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw StlError(fmt::format("{}: a vertex coordinate is not finite", path));
  apply(v, transform);
  return v;
}

void write_stl_ascii(const std::string& path, const std::vector<Vec3>& v, const std::string& name) {
  std::ofstream out(path);
  out << "solid " << name << "\n";
  for (std::size_t t = 0; t + 2 < v.size(); t += 3) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) out << fmt::format("      vertex {:.17g} {:.17g} {:.17g}\n", v[t + k].x, v[t + k].y, v[t + k].z);
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid " << name << "\n";
  if (!out) throw StlError(fmt::format("{}: could not write the STL file", path));
}

void write_stl_binary(const std::string& path, const std::vector<Vec3>& v) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "binary STL written by Winnow";
  out.write(header, 80);
  const std::uint32_t n = std::uint32_t(v.size() / 3);
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (std::uint32_t t = 0; t < n; ++t) {
    const Vec3 a = v[3 * t], b = v[3 * t + 1], c = v[3 * t + 2];
    const Vec3 nrm = cross(b - a, c - a);
    const float f[12] = {float(nrm.x), float(nrm.y), float(nrm.z), float(a.x), float(a.y), float(a.z),
                         float(b.x),   float(b.y),   float(b.z),   float(c.x), float(c.y), float(c.z)};
    out.write(reinterpret_cast<const char*>(f), sizeof f);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  if (!out) throw StlError(fmt::format("{}: could not write the STL file", path));
}

}  // namespace winnow
