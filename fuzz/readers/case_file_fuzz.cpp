// libFuzzer target for the case-file readers (formats/case_file.hpp,
// formats/cfd_case.hpp): arbitrary bytes as a case.toml, read as `winnow dem`
// and, when it has a [cfd] table, as `winnow run` read it. A refusal with a
// message (CaseError, a std::runtime_error naming the key) is what the
// readers are for; a crash, a sanitizer report, an allocation past
// libFuzzer's limit or a read that hangs is a finding. The build caps the
// memory the readers believe the machine has (WINNOW_FUZZ_MEMORY_BYTES), so
// that an absurd sphere count is refused by the reader's own estimate
// before it could reach libFuzzer's limit. The seeds are the repository's
// cases (fuzz/run_reader_fuzz.sh copies them); the STL files they name are
// written next to the input. Build and run: fuzz/run_reader_fuzz.sh.
#include <cstdlib>
#include <new>
#include <vector>

#include "formats/case_file.hpp"
#include "formats/cfd_case.hpp"
#include "formats/stl_reader.hpp"
#include "fuzz_file.hpp"

using namespace winnow;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The meshes the repository's cases name, as small stand-ins.
  const std::vector<Vec3> tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const char* name : {"hopper.stl", "walls.stl", "ramp.stl"})
    write_stl_ascii((fuzz::scratch_dir() / name).string(), tri);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_input("case.toml", data, size);
  try {
    const DemCase c = read_dem_case(path);
    if (c.has_cfd) read_cfd_case(path);
  } catch (const std::bad_alloc&) {
    std::abort();  // an allocation the reader should have refused by its estimate
  } catch (const std::runtime_error&) {
    // Refused with a message.
  }
  return 0;
}
