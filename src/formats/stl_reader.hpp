#pragma once
// STL triangle files, ASCII or binary (told apart by the binary layout:
// 80-byte header, uint32 count, 50 bytes per triangle), with a scale,
// rotation and translation applied on load: x' = R (s x) + t.
#include <stdexcept>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace winnow {

class StlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StlTransform {
  Vec3 scale{1.0, 1.0, 1.0};  // per axis, applied first
  Vec3 rotation_axis{0.0, 0.0, 1.0};
  double rotation_degrees = 0.0;  // about rotation_axis through the origin, after scaling
  Vec3 translation;               // last
};

// Three vertices per triangle. Throws StlError naming the file (and, for
// ASCII, the line) for a missing, truncated or malformed file, or one with
// no triangles or non-finite coordinates. Facet normals in the file are
// ignored: meshes are two-sided.
std::vector<Vec3> read_stl(const std::string& path, const StlTransform& transform = {});

// Writers, for tests and for users converting meshes.
void write_stl_ascii(const std::string& path, const std::vector<Vec3>& vertices, const std::string& name = "winnow");
void write_stl_binary(const std::string& path, const std::vector<Vec3>& vertices);

}  // namespace winnow
