// libFuzzer target for the STL reader (formats/stl_reader.hpp): arbitrary bytes
// as an STL file, ASCII or binary, read with a non-trivial transform. The
// reader may refuse the file (StlError); anything else — a crash, a
// sanitizer report, another exception, a triangle with a non-finite vertex
// — is a finding. Build and run: fuzz/run_reader_fuzz.sh.
#include <cmath>
#include <cstdlib>
#include <vector>

#include "formats/stl_reader.hpp"
#include "fuzz_file.hpp"

using namespace winnow;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = fuzz::seed_dir();
  if (seeds.empty()) return 0;
  // A tetrahedron, once in each encoding.
  const std::vector<Vec3> tet{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0}, {0, 0, 1},
                              {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  write_stl_ascii(seeds + "/tet_ascii.stl", tet, "tet");
  write_stl_binary(seeds + "/tet_binary.stl", tet);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_input("input.stl", data, size);
  StlTransform t;
  t.scale = {1e-3, 2e-3, 1e-3};
  t.rotation_degrees = 30.0;
  t.translation = {0.1, 0.0, -0.2};
  try {
    const std::vector<Vec3> v = read_stl(path, t);
    // The reader promises whole triangles of finite vertices.
    if (v.empty() || v.size() % 3 != 0) std::abort();
    for (const Vec3& p : v)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
  } catch (const StlError&) {
    // Refused with a message: what the reader is for.
  }
  return 0;
}
