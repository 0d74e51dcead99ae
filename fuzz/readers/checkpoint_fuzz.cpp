// libFuzzer target for the checkpoint reader (formats/checkpoint.hpp) and for
// restoring what it accepts (DemSystem::restore) into the system of a small
// case, then stepping it. The input's last 8 bytes are replaced by the
// FNV-1a hash of the rest, so that mutations reach the section parser and
// the restore instead of stopping at the checksum (the checksum's own
// refusal is tested in tests/test_checkpoint.cpp). Refusals
// (CheckpointError, std::invalid_argument, a run-time error with a message)
// are what the code is for; a crash, a sanitizer report or an allocation
// past libFuzzer's limit is a finding. Build and run: fuzz/run_reader_fuzz.sh.
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"
#include "formats/stl_reader.hpp"
#include "fuzz_file.hpp"

using namespace winnow;

namespace {

// 27 frictional spheres with elastic-plastic rolling (rolling springs per
// pair), a box, a tilted triangle mesh (mesh-contact slots), an outlet and
// a feed (an insertion state): every section of the format is non-empty.
const char* const kCase = R"(
[simulation]
end_time = 1.0
rayleigh_fraction = 0.2
gravity = [0.0, 0.0, -9.81]
[contact]
rolling_resistance = "elastic_plastic"
[[material]]
name = "beads"
young_modulus = 1.0e7
poisson_ratio = 0.3
density = 2700.0
restitution = 0.9
friction = 0.3
rolling_friction = 0.05
[[wall]]
type = "box"
material = "beads"
min = [0.0, 0.0, 0.0]
max = [0.02, 0.02, 0.03]
[[mesh]]
file = "ramp.stl"
material = "beads"
[[lattice]]
material = "beads"
diameter = 0.004
count = [3, 3, 3]
spacing = 0.0041
origin = [0.005, 0.005, 0.0021]
[[insertion]]
material = "beads"
diameter = 0.003
min = [0.002, 0.002, 0.02]
max = [0.018, 0.018, 0.028]
count = 5
seed = 3
[[outlet]]
name = "top"
type = "plane"
point = [0.0, 0.0, 0.029]
normal = [0.0, 0.0, 1.0]
)";

const DemCase& small_case() {
  static const DemCase c = [] {
    const auto dir = fuzz::scratch_dir();
    write_stl_ascii((dir / "ramp.stl").string(),
                    {{0.0, 0.0, 0.0005}, {0.02, 0.0, 0.0025}, {0.02, 0.02, 0.0025},
                     {0.0, 0.0, 0.0005}, {0.02, 0.02, 0.0025}, {0.0, 0.02, 0.0005}});
    const std::string path = (dir / "case.toml").string();
    fuzz::write_input("case.toml", reinterpret_cast<const std::uint8_t*>(kCase), std::strlen(kCase));
    return read_dem_case(path);
  }();
  return c;
}

std::unique_ptr<DemSystem> make_system() {
  const DemCase& c = small_case();
  auto sys = std::make_unique<DemSystem>(c.particles, c.walls, c.materials, c.overrides, c.settings);
  return sys;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = fuzz::seed_dir();
  if (seeds.empty()) return 0;
  auto sys = make_system();
  sys->run(400);  // contacts, wall and mesh histories, list rebuilds, the feed
  DemState s = sys->save();
  write_checkpoint(seeds + "/dem.wnc", s);
  // As a coupled server writes it: the fluid-force sections too.
  const std::size_t n = s.particles.size();
  s.fluid.present = true;
  s.fluid.host_cell.assign(n, 0);
  s.fluid.drag_force.assign(n, Vec3{0.0, 0.0, 1e-6});
  s.fluid.fluid_velocity.assign(n, Vec3{0.0, 0.0, 0.1});
  s.fluid.drag_coefficient.assign(n, 1e-5);
  s.fluid.void_fraction.assign(n, 0.6);
  write_checkpoint(seeds + "/coupled.wnc", s);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> bytes(data, data + size);
  if (size >= 24) {
    const std::uint64_t h = fnv1a64(bytes.data(), size - 8);
    std::memcpy(bytes.data() + size - 8, &h, 8);  // little-endian, as the format
  }
  const std::string path = fuzz::write_input("input.wnc", bytes.data(), bytes.size());
  try {
    read_checkpoint_spheres(path);
  } catch (const CheckpointError&) {
  }
  DemState s;
  try {
    s = read_checkpoint(path);
  } catch (const CheckpointError&) {
    return 0;
  }
  auto sys = make_system();
  try {
    sys->restore(s);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  try {
    sys->run(3);
    sys->save();
  } catch (const std::bad_alloc&) {
    std::abort();  // an allocation the code should have bounded
  } catch (const std::runtime_error&) {
    // A state the run refuses with a message (non-finite values, ...).
  }
  return 0;
}
