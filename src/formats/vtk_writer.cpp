#include "formats/vtk_writer.hpp"

#include "formats/atomic_file.hpp"

#include <cstdint>
#include <cstdio>
#include <fmt/format.h>
#include <stdexcept>
#include <cerrno>
#include <cstring>

namespace winnow {

namespace {

// One appended array: `count` values of `type` (components each) taken in
// place from `data`, or, for connectivity and offsets (data null), the
// Int64 sequence start, start + step, ... generated as it is written. The
// writer streams the file array by array, so a frame of millions of
// spheres holds no second copy of its arrays (issue 15: the old
// string-built file peaked at about 600 bytes per sphere above the run).
// A gathered array (`column` set) is fetched when it is written and
// written in `order`, in chunks.
struct AppendedArray {
  std::string name, type;
  int components;
  const void* data;
  std::size_t count, value_bytes;
  std::int64_t start = 0, step = 0;
  const ParticleColumn* column = nullptr;
  const std::vector<int>* order = nullptr;
  std::uint64_t bytes() const { return count * value_bytes; }
};

AppendedArray gathered(const ParticleColumn& c, const std::vector<int>& order) {
  AppendedArray a{c.name, c.type, c.components, nullptr, order.size(), c.value_bytes};
  a.column = &c;
  a.order = &order;
  return a;
}

constexpr std::size_t kChunkValues = 1 << 16;

template <class Out>
void write_gathered(Out& f, const AppendedArray& a) {
  std::vector<unsigned char> values;
  a.column->fetch(values);
  const std::size_t vb = a.value_bytes;
  const std::vector<int>& order = *a.order;
  for (int k : order)
    if (k < 0 || std::size_t(k) * vb >= values.size())
      throw std::logic_error(fmt::format("frame column {}: {} bytes fetched, particle {} asked for", a.name,
                                         values.size(), k));
  std::vector<unsigned char> chunk;
  for (std::size_t at = 0; at < a.count; at += kChunkValues) {
    const std::size_t m = std::min(kChunkValues, a.count - at);
    chunk.resize(m * vb);
    for (std::size_t k = 0; k < m; ++k) std::memcpy(&chunk[k * vb], &values[std::size_t(order[at + k]) * vb], vb);
    f.write(chunk.data(), chunk.size());
  }
}

template <class T>
AppendedArray array_of(std::string name, std::string type, int components, const T* data, std::size_t count) {
  return {std::move(name), std::move(type), components, data, count, sizeof(T)};
}

AppendedArray int64_sequence(std::string name, std::size_t count, std::int64_t start, std::int64_t step) {
  return {std::move(name), "Int64", 1, nullptr, count, sizeof(std::int64_t), start, step};
}

// Collects the arrays' XML entries (with their offsets into the appended
// block), then writes the XML and the block.
class AppendedFile {
 public:
  std::string xml;
  void add(const AppendedArray& a) {
    xml += fmt::format(
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n", a.type,
        a.name, a.components, offset_);
    offset_ += sizeof(std::uint64_t) + a.bytes();
    arrays_.push_back(a);
  }
  void write(const std::string& path, const std::string& closing) {
    AtomicFile f(path);
    const std::string head = xml + "<AppendedData encoding=\"raw\">\n_";
    f.write(head.data(), head.size());
    for (const AppendedArray& a : arrays_) {
      const std::uint64_t len = a.bytes();
      f.write(&len, sizeof len);
      if (a.data) {
        f.write(a.data, len);
        continue;
      }
      if (a.column) {
        write_gathered(f, a);
        continue;
      }
      std::vector<std::int64_t> chunk;
      for (std::size_t at = 0; at < a.count; at += kChunkValues) {
        chunk.resize(std::min(kChunkValues, a.count - at));
        for (std::size_t k = 0; k < chunk.size(); ++k) chunk[k] = a.start + a.step * std::int64_t(at + k);
        f.write(chunk.data(), chunk.size() * sizeof(std::int64_t));
      }
    }
    const std::string tail = "\n</AppendedData>\n" + closing;
    f.write(tail.data(), tail.size());
    f.commit(Durability::buffered);
  }

 private:
  std::uint64_t offset_ = 0;
  std::vector<AppendedArray> arrays_;
};

// One PolyData piece of n points whose `n_cells` cells are all `cells`
// ("Verts" for particles, "Polys" for triangles), appended raw binary.
void write_polydata(const std::string& path, std::size_t n, std::size_t n_cells, const char* cells,
                    const std::vector<AppendedArray>& point_data, const AppendedArray& points,
                    const AppendedArray& conn, const AppendedArray& offs) {
  const bool verts = std::string(cells) == "Verts";
  AppendedFile file;
  std::string& xml = file.xml;
  xml += "<?xml version=\"1.0\"?>\n";
  xml += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += "<PolyData>\n";
  xml += fmt::format(
      "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
      "NumberOfPolys=\"{}\">\n",
      n, verts ? n_cells : 0, verts ? 0 : n_cells);
  if (!point_data.empty()) {
    xml += "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    for (const AppendedArray& a : point_data) file.add(a);
    xml += "</PointData>\n";
  }
  xml += "<Points>\n";
  file.add(points);
  xml += fmt::format("</Points>\n<{}>\n", cells);
  file.add(conn);
  file.add(offs);
  xml += fmt::format("</{}>\n</Piece>\n</PolyData>\n", cells);
  file.write(path, "</VTKFile>\n");
}

}  // namespace


void write_particles_vtp(const std::string& path, const HostParticles& p) {
  const std::size_t n = p.size();
  std::vector<AppendedArray> point_data = {
      array_of("id", "Int64", 1, p.id.data(), n),
      array_of("type", "Int32", 1, p.material.data(), n),
      array_of("radius", "Float64", 1, p.radius.data(), n),
      array_of("velocity", "Float64", 3, p.vel.data(), n),
      array_of("angular_velocity", "Float64", 3, p.omega.data(), n),
      array_of("force", "Float64", 3, p.force.data(), n),
  };
  // One vertex cell per particle: connectivity 0, 1, ..., offsets 1, 2, ...
  write_polydata(path, n, n, "Verts", point_data, array_of("position", "Float64", 3, p.pos.data(), n),
                 int64_sequence("connectivity", n, 0, 1), int64_sequence("offsets", n, 1, 1));
}

void write_particles_vtp(const std::string& path, const std::vector<int>& order, const ParticleColumn& position,
                         const std::vector<ParticleColumn>& point_data) {
  const std::size_t n = order.size();
  std::vector<AppendedArray> arrays;
  for (const ParticleColumn& c : point_data) arrays.push_back(gathered(c, order));
  write_polydata(path, n, n, "Verts", arrays, gathered(position, order), int64_sequence("connectivity", n, 0, 1),
                 int64_sequence("offsets", n, 1, 1));
}

void write_triangles_vtp(const std::string& path, const std::vector<Vec3>& vertices) {
  const std::size_t n = vertices.size(), cells = n / 3;
  write_polydata(path, n, cells, "Polys", {}, array_of("position", "Float64", 3, vertices.data(), n),
                 int64_sequence("connectivity", n, 0, 1), int64_sequence("offsets", cells, 3, 3));
}

void write_rectilinear_vtr(const std::string& path, const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& z, const std::vector<CellField>& cell_data) {
  if (x.size() < 2 || y.size() < 2 || z.size() < 2)
    throw std::invalid_argument("a rectilinear grid needs at least two faces per axis");
  const std::size_t cells = (x.size() - 1) * (y.size() - 1) * (z.size() - 1);
  AppendedFile file;
  std::string& xml = file.xml;
  const std::string extent = fmt::format("0 {} 0 {} 0 {}", x.size() - 1, y.size() - 1, z.size() - 1);
  xml += "<?xml version=\"1.0\"?>\n";
  xml += "<VTKFile type=\"RectilinearGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
  xml += fmt::format("<RectilinearGrid WholeExtent=\"{}\">\n<Piece Extent=\"{}\">\n<CellData>\n", extent, extent);
  for (const CellField& f : cell_data) {
    if (f.components < 1 || f.values.size() != cells * std::size_t(f.components))
      throw std::invalid_argument(fmt::format("cell field {} has {} values for {} cells of {} components", f.name,
                                              f.values.size(), cells, f.components));
    file.add(array_of(f.name, "Float64", f.components, f.values.data(), f.values.size()));
  }
  xml += "</CellData>\n<Coordinates>\n";
  file.add(array_of("x", "Float64", 1, x.data(), x.size()));
  file.add(array_of("y", "Float64", 1, y.data(), y.size()));
  file.add(array_of("z", "Float64", 1, z.data(), z.size()));
  xml += "</Coordinates>\n</Piece>\n</RectilinearGrid>\n";
  file.write(path, "</VTKFile>\n");
}

int PvdSeries::keep_existing_before(double time) {
  frames_.clear();
  std::FILE* f = std::fopen(path_.c_str(), "r");
  if (!f) return 0;
  char line[4096];
  while (std::fgets(line, sizeof line, f)) {
    double t = 0.0;
    char file[1024];
    // Strictly before: the frame a run wrote as it stopped, at the restart
    // time itself, is not kept (the .pvd holds 9 significant digits, hence
    // the margin), so the resumed series is the one a run that never
    // stopped writes.
    if (std::sscanf(line, "<DataSet timestep=\"%lf\" group=\"\" part=\"0\" file=\"%1023[^\"]\"", &t, file) == 2 &&
        t < time * (1.0 - 1e-9))
      frames_.emplace_back(t, file);
  }
  std::fclose(f);
  return int(frames_.size());
}

void PvdSeries::add(double time, const std::string& file) {
  frames_.emplace_back(time, file);
  std::string xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [t, f] : frames_)
    xml += fmt::format("<DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
  xml += "</Collection>\n</VTKFile>\n";
  write_file_atomically(path_, xml, Durability::buffered);
}

}  // namespace winnow
