#include "dem/particle_gather.hpp"

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"

namespace winnow {

namespace {

struct Radius {
  const double* r;
  WINNOW_HD double operator()(std::size_t i) const { return r[i]; }
};

// Exclusive scan of keep[] into index[] (stream compaction): returns how many are kept.
std::size_t compact_index(GatherScratch& s, std::size_t n) {
  s.index.resize(n);
  return std::size_t(exclusive_scan(s.keep.data(), s.index.data(), n));
}

}  // namespace

double largest_particle_radius(const Particles& p) {
  if (p.size() == 0) return 0.0;
  return transform_reduce_index(p.size(), Radius{p.radius.data()}, 0.0, MaxOp{});
}

HostParticles particles_in_box(const Particles& p, Vec3 lo, Vec3 hi, GatherScratch& s) {
  HostParticles out;
  const std::size_t n = p.size();
  if (n == 0) return out;
  s.keep.resize(n);
  int* keep = s.keep.data();
  const Vec3* pos = p.pos.data();
  // The same comparisons as Inserter::insert's filter, so the subset is exact.
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    const Vec3 x = pos[i];
    keep[i] = !(x.x < lo.x || x.x > hi.x || x.y < lo.y || x.y > hi.y || x.z < lo.z || x.z > hi.z);
  });
  const std::size_t m = compact_index(s, n);
  if (m == 0) return out;
  s.pos.resize(m);
  s.value.resize(m);
  const int* index = s.index.data();
  const double* radius = p.radius.data();
  Vec3* out_pos = s.pos.data();
  double* out_r = s.value.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    if (!keep[i]) return;
    out_pos[index[i]] = pos[i];
    out_r[index[i]] = radius[i];
  });
  s.pos.copy_to_host(out.pos);
  s.value.copy_to_host(out.radius);
  return out;
}

void gather_flagged(const Particles& p, const DeviceArray<std::uint8_t>& flags, std::vector<std::uint8_t>& flag_out,
                    std::vector<double>& mass_out, GatherScratch& s) {
  flag_out.clear();
  mass_out.clear();
  const std::size_t n = p.size();
  if (n == 0) return;
  s.keep.resize(n);
  int* keep = s.keep.data();
  const std::uint8_t* f = flags.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) { keep[i] = f[i] != 0; });
  const std::size_t m = compact_index(s, n);
  if (m == 0) return;
  s.tag.resize(m);
  s.value.resize(m);
  const int* index = s.index.data();
  const double* mass = p.mass.data();
  std::uint8_t* out_tag = s.tag.data();
  double* out_mass = s.value.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t i) {
    if (!f[i]) return;
    out_tag[index[i]] = f[i];
    out_mass[index[i]] = mass[i];
  });
  s.tag.copy_to_host(flag_out);
  s.value.copy_to_host(mass_out);
}

}  // namespace winnow
