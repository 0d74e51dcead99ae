#include "dem/insertion.hpp"

#include <climits>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace winnow {

namespace {

constexpr double pi = 3.14159265358979323846;
// A sphere fed through a face sits this fraction of its radius further
// downstream than tangent, so a wall in the face's plane is not touched.
constexpr double face_clearance = 1e-6;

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

void check_face(InsertionSpec& s) {
  InsertionFace& f = *s.face;
  if (!(norm(f.normal) > 0.0)) throw std::invalid_argument("an insertion face needs a non-zero normal");
  f.normal = (1.0 / norm(f.normal)) * f.normal;
  const Vec3 u = f.axis_u - dot(f.axis_u, f.normal) * f.normal;
  if (!(norm(u) > 1e-12 * norm(f.axis_u)))
    throw std::invalid_argument("an insertion face's axis_u must not be parallel to its normal");
  f.axis_u = (1.0 / norm(u)) * u;
  const double r = s.size.max_radius();
  if (!(f.half_u > r && f.half_v > r))
    throw std::invalid_argument("an insertion face must be wider than the largest sphere diameter along both axes");
  if (!(dot(s.velocity, f.normal) > 0.0))
    throw std::invalid_argument("a feed through a face needs a velocity with a positive component along its normal");
  if (s.count > 0 || !(s.rate > 0.0 || s.mass_rate > 0.0))
    throw std::invalid_argument("a face feeds continuously: give a rate or a mass rate, not a count");
}

void check_cylinder(InsertionSpec& s) {
  InsertionCylinder& c = *s.cylinder;
  if (!(norm(c.axis) > 0.0)) throw std::invalid_argument("an insertion cylinder needs a non-zero axis");
  c.axis = (1.0 / norm(c.axis)) * c.axis;
  const double d = 2.0 * s.size.max_radius();
  if (!(c.inner_radius >= 0.0 && c.radius - c.inner_radius > d && c.length > d))
    throw std::invalid_argument(
        "an insertion cylinder must be longer, and its radius must exceed its inner radius by more, than the "
        "largest sphere diameter");
}

// Two unit vectors that make a right-handed frame with the unit `axis`.
void perpendicular_axes(Vec3 axis, Vec3& e1, Vec3& e2) {
  const Vec3 a = std::fabs(axis.x) <= std::fabs(axis.y) && std::fabs(axis.x) <= std::fabs(axis.z) ? Vec3{1, 0, 0}
                 : std::fabs(axis.y) <= std::fabs(axis.z)                                        ? Vec3{0, 1, 0}
                                                                                                 : Vec3{0, 0, 1};
  e1 = cross(axis, a);
  e1 = (1.0 / norm(e1)) * e1;
  e2 = cross(axis, e1);
}

}  // namespace

Inserter::Inserter(const InsertionSpec& spec) : spec_(spec), rng_(spec.seed) {
  const double r = spec.size.max_radius();
  if (!(spec.size.min_radius() > 0.0)) throw std::invalid_argument("an insertion needs spheres of a diameter > 0");
  if (spec_.face && spec_.cylinder) throw std::invalid_argument("an insertion takes a face or a cylinder, not both");
  if (spec_.face)
    check_face(spec_);
  else if (spec_.cylinder)
    check_cylinder(spec_);
  else if (!(spec.hi.x - spec.lo.x > 2 * r && spec.hi.y - spec.lo.y > 2 * r && spec.hi.z - spec.lo.z > 2 * r))
    throw std::invalid_argument("an insertion region must be wider than the largest sphere diameter in every axis");
  if (spec_.batch > 0 && (spec_.face || !(spec_.interval > 0.0) || spec_.count > 0 || spec_.rate > 0.0))
    throw std::invalid_argument("a batch feed needs a region, an interval > 0 and no count or rate");
  if (spec_.mass_rate > 0.0 && !(spec_.density > 0.0))
    throw std::invalid_argument("a mass feed needs a density > 0");
  if (spec_.mass_rate > 0.0 && !(spec_.rate > 0.0))
    spec_.rate = spec_.mass_rate / (spec_.density * spec_.size.mean_volume());
  next_radius_ = spec_.size.sample_radius(rng_);
}

bool Inserter::by_mass() const { return spec_.count <= 0 && spec_.mass_rate > 0.0 && !spec_.size.is_fixed(); }

double Inserter::requested_mass(double t) const {
  return spec_.mass_rate * std::fmax(0.0, std::fmin(t, spec_.end) - spec_.start);
}

// As HostParticles::add computes it.
double Inserter::sphere_mass(double r) const { return spec_.density * 4.0 / 3.0 * pi * r * r * r; }

bool Inserter::due(double t) const {
  if (!by_mass()) return target(t) > inserted_;
  return t >= spec_.start && inserted_mass_ + sphere_mass(next_radius_) <= requested_mass(t);
}

long Inserter::target(double t) const {
  if (t < spec_.start) return 0;
  if (spec_.count > 0) return spec_.count;
  if (spec_.batch > 0) {
    // Batches at start + k interval, k = 0, 1, ... while within end; the
    // 1e-9 lets a step that lands on a batch time by rounding take it.
    // (As a double first: a tiny interval over a long run must not
    // overflow the count.)
    const double span = std::fmin(t, spec_.end) - spec_.start;
    const double owed = double(spec_.batch) * (std::floor(span / spec_.interval + 1e-9) + 1.0);
    return owed < 9e18 ? long(owed) : LONG_MAX;
  }
  if (by_mass()) {
    if (!due(t)) return inserted_;
    const double owed = requested_mass(t) - inserted_mass_ - sphere_mass(next_radius_);
    return inserted_ + 1 + long(std::floor(owed / (spec_.density * spec_.size.mean_volume())));
  }
  const double active = std::fmin(t, spec_.end) - spec_.start;
  return long(std::floor(spec_.rate * active + 1e-9));
}

// Centres are drawn from a box or a cylinder (regions) or a rectangle
// (faces); this box holds every centre that can be drawn.
void Inserter::placement_box(Vec3& lo, Vec3& hi) const {
  if (spec_.cylinder) {
    // The ends are discs of the radius: along axis k a disc reaches
    // radius sqrt(1 - a_k^2) either way of its centre.
    const InsertionCylinder& c = *spec_.cylinder;
    const Vec3 top = c.base + c.length * c.axis;
    const Vec3 reach{c.radius * std::sqrt(std::fmax(0.0, 1.0 - c.axis.x * c.axis.x)),
                     c.radius * std::sqrt(std::fmax(0.0, 1.0 - c.axis.y * c.axis.y)),
                     c.radius * std::sqrt(std::fmax(0.0, 1.0 - c.axis.z * c.axis.z))};
    lo = Vec3{std::fmin(c.base.x, top.x), std::fmin(c.base.y, top.y), std::fmin(c.base.z, top.z)} - reach;
    hi = Vec3{std::fmax(c.base.x, top.x), std::fmax(c.base.y, top.y), std::fmax(c.base.z, top.z)} + reach;
    return;
  }
  if (!spec_.face) {
    lo = spec_.lo;
    hi = spec_.hi;
    return;
  }
  const InsertionFace& f = *spec_.face;
  const Vec3 v = cross(f.normal, f.axis_u), deep = (spec_.size.max_radius() * (1.0 + face_clearance)) * f.normal;
  lo = hi = f.center;
  for (double su : {-1.0, 1.0})
    for (double sv : {-1.0, 1.0})
      for (double sn : {0.0, 1.0}) {
        const Vec3 c = f.center + (su * f.half_u) * f.axis_u + (sv * f.half_v) * v + sn * deep;
        lo = {std::fmin(lo.x, c.x), std::fmin(lo.y, c.y), std::fmin(lo.z, c.z)};
        hi = {std::fmax(hi.x, c.x), std::fmax(hi.y, c.y), std::fmax(hi.z, c.z)};
      }
}

// Region positions use std::uniform_real_distribution as they always have
// (so fixed-size fills reproduce earlier runs); faces use uniform_01.
Vec3 Inserter::draw_centre(double r) {
  const double m = spec_.size.max_radius();
  if (spec_.cylinder) {
    // Uniform in volume: the squared distance from the axis is uniform.
    const InsertionCylinder& c = *spec_.cylinder;
    const double a = c.inner_radius > 0.0 ? c.inner_radius + m : 0.0, b = c.radius - m;
    const double rho = std::sqrt(a * a + uniform_01(rng_) * (b * b - a * a));
    const double theta = 2.0 * pi * uniform_01(rng_);
    const double t = m + uniform_01(rng_) * (c.length - 2.0 * m);
    Vec3 e1, e2;
    perpendicular_axes(c.axis, e1, e2);
    return c.base + t * c.axis + (rho * std::cos(theta)) * e1 + (rho * std::sin(theta)) * e2;
  }
  if (!spec_.face) {
    std::uniform_real_distribution<double> ux(spec_.lo.x + m, spec_.hi.x - m), uy(spec_.lo.y + m, spec_.hi.y - m),
        uz(spec_.lo.z + m, spec_.hi.z - m);
    return Vec3{ux(rng_), uy(rng_), uz(rng_)};
  }
  const InsertionFace& f = *spec_.face;
  const double a = (2.0 * uniform_01(rng_) - 1.0) * (f.half_u - m);
  const double b = (2.0 * uniform_01(rng_) - 1.0) * (f.half_v - m);
  return f.center + a * f.axis_u + b * cross(f.normal, f.axis_u) + (r * (1.0 + face_clearance)) * f.normal;
}

void Inserter::neighbourhood(double largest_existing, Vec3& lo, Vec3& hi) const {
  const double largest = std::fmax(spec_.size.max_radius(), largest_existing);
  const double reach = spec_.size.max_radius() + largest;
  placement_box(lo, hi);
  lo = lo - Vec3{reach, reach, reach};
  hi = hi + Vec3{reach, reach, reach};
}

HostParticles Inserter::insert(double t, const HostParticles& existing, std::int64_t next_id,
                               const std::vector<Wall>& walls, const MeshWalls* meshes, int attempts,
                               double largest_existing) {
  HostParticles out;
  if (!due(t)) return out;
  double largest = spec_.size.max_radius();
  if (largest_existing >= 0.0)
    largest = std::fmax(largest, largest_existing);
  else
    for (double r : existing.radius) largest = std::fmax(largest, r);
  // The grid holds whatever could touch a sphere placed here. Keys hash
  // cell coordinates, so a collision only costs extra distance tests.
  OverlapGrid grid(2.0 * largest);
  Vec3 lo, hi;
  neighbourhood(largest, lo, hi);
  for (std::size_t i = 0; i < existing.pos.size(); ++i) {
    const Vec3 x = existing.pos[i];
    // Written so that a non-finite position (never in a sound state) is
    // left out too rather than hashed (found by fuzz/readers/checkpoint_fuzz.cpp).
    if (!(x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z)) continue;
    grid.add(x, existing.radius[i]);
  }
  auto find_spot = [&](double r, Vec3& x) {
    for (int a = 0; a < attempts; ++a) {
      x = draw_centre(r);
      if (grid.free(x, r) && !touches_a_wall(walls, x, r) && !(meshes && meshes->touches(x, r))) return true;
    }
    return false;
  };
  // A sphere that finds no spot waits (with its size) for a later call; ten
  // such in a row mean the region is full for now. A count is bounded by
  // the spheres owed, a mass by due().
  const long budget = by_mass() ? LONG_MAX : target(t) - inserted_;
  for (long k = 0, misses = 0; k < budget && misses < 10 && due(t); ++k) {
    const double r = next_radius_;
    Vec3 x;
    if (!find_spot(r, x)) {
      ++misses;
      continue;
    }
    misses = 0;
    grid.add(x, r);
    out.add(x, spec_.velocity, r, spec_.density, spec_.material, next_id++);
    ++inserted_;
    inserted_mass_ += out.mass.back();
    next_radius_ = spec_.size.sample_radius(rng_);
  }
  return out;
}

std::string Inserter::state() const {
  std::ostringstream s;
  s << inserted_ << ' ' << rng_ << ' ' << std::setprecision(17) << inserted_mass_ << ' ' << next_radius_;
  return s.str();
}

void Inserter::set_state(const std::string& text) {
  std::istringstream s(text);
  if (!(s >> inserted_ >> rng_)) throw std::invalid_argument("unreadable insertion state");
  if (s >> inserted_mass_ >> next_radius_) return;
  // Written before size distributions existed: one size, none drawn ahead.
  if (!spec_.size.is_fixed()) throw std::invalid_argument("the insertion state predates size distributions");
  next_radius_ = spec_.size.min_radius();
  inserted_mass_ = double(inserted_) * sphere_mass(next_radius_);
}

}  // namespace winnow
