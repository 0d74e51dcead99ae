#include "dem/insertion.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace winnow {

namespace {

// Spheres near the region, hashed into cells of the largest diameter, for
// overlap tests of candidate positions.
class OverlapGrid {
 public:
  OverlapGrid(double cell) : cell_(cell) {}
  void add(Vec3 x, double r) {
    cells_[key(cell_of(x.x), cell_of(x.y), cell_of(x.z))].push_back({x, r});
  }
  bool free(Vec3 x, double r) const {
    const long cx = cell_of(x.x), cy = cell_of(x.y), cz = cell_of(x.z);
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (const Sphere& s : it->second) {
            const double d = r + s.r;
            if (norm2(x - s.x) < d * d) return false;
          }
        }
    return true;
  }

 private:
  struct Sphere {
    Vec3 x;
    double r;
  };
  long cell_of(double v) const { return long(std::floor(v / cell_)); }
  static std::uint64_t key(long x, long y, long z) {
    return (std::uint64_t(x) * 73856093u) ^ (std::uint64_t(y) * 19349663u) ^ (std::uint64_t(z) * 83492791u);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<Sphere>> cells_;
};

bool touches_a_wall(const std::vector<Wall>& walls, Vec3 x, double r) {
  Vec3 n;
  double overlap;
  for (const Wall& w : walls)
    if (wall_contact(w, x, r, n, overlap)) return true;
  return false;
}

}  // namespace

Inserter::Inserter(const InsertionSpec& spec) : spec_(spec), rng_(spec.seed) {
  const double r = spec.radius;
  if (!(r > 0.0) || !(spec.hi.x - spec.lo.x > 2 * r && spec.hi.y - spec.lo.y > 2 * r && spec.hi.z - spec.lo.z > 2 * r))
    throw std::invalid_argument("an insertion region must be wider than one sphere diameter in every axis");
}

long Inserter::target(double t) const {
  if (t < spec_.start) return 0;
  if (spec_.count > 0) return spec_.count;
  const double active = std::fmin(t, spec_.end) - spec_.start;
  return long(std::floor(spec_.rate * active + 1e-9));
}

HostParticles Inserter::insert(double t, const HostParticles& existing, std::int64_t next_id,
                               const std::vector<Wall>& walls, int attempts) {
  HostParticles out;
  const long want = target(t) - inserted_;
  if (want <= 0) return out;
  double largest = spec_.radius;
  for (double r : existing.radius) largest = std::fmax(largest, r);
  // The grid holds whatever could touch a sphere placed in the region. Keys
  // hash cell coordinates, so a collision only costs extra distance tests.
  OverlapGrid grid(2.0 * largest);
  const double reach = spec_.radius + largest;
  for (std::size_t i = 0; i < existing.size(); ++i) {
    const Vec3 x = existing.pos[i];
    if (x.x < spec_.lo.x - reach || x.x > spec_.hi.x + reach || x.y < spec_.lo.y - reach ||
        x.y > spec_.hi.y + reach || x.z < spec_.lo.z - reach || x.z > spec_.hi.z + reach)
      continue;
    grid.add(x, existing.radius[i]);
  }
  const double r = spec_.radius;
  std::uniform_real_distribution<double> ux(spec_.lo.x + r, spec_.hi.x - r), uy(spec_.lo.y + r, spec_.hi.y - r),
      uz(spec_.lo.z + r, spec_.hi.z - r);
  // A sphere that finds no spot is skipped; ten such in a row mean the
  // region is full for now.
  for (long k = 0, misses = 0; k < want && misses < 10; ++k) {
    bool placed = false;
    for (int a = 0; a < attempts && !placed; ++a) {
      const Vec3 x{ux(rng_), uy(rng_), uz(rng_)};
      if (!grid.free(x, r) || touches_a_wall(walls, x, r)) continue;
      grid.add(x, r);
      out.add(x, spec_.velocity, r, spec_.density, spec_.material, next_id++);
      placed = true;
    }
    misses = placed ? 0 : misses + 1;
  }
  inserted_ += long(out.size());
  return out;
}

std::string Inserter::state() const {
  std::ostringstream s;
  s << inserted_ << ' ' << rng_;
  return s.str();
}

void Inserter::set_state(const std::string& text) {
  std::istringstream s(text);
  if (!(s >> inserted_ >> rng_)) throw std::invalid_argument("unreadable insertion state");
}

}  // namespace winnow
