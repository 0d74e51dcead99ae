#pragma once
// Insertion of new spheres, with sizes drawn from a SizeDistribution: into a
// box or a cylindrical (or annular) region (all at once, a random fill to a
// count, or continuously at a rate), or continuously through a rectangular
// face. Each sphere goes to a
// random spot where it overlaps no sphere already there and no wall. Host
// code; the DEM system appends what it returns.
//
// Feeds: a `rate` feed owes floor(rate (t - start)) spheres by time t; a
// batch feed owes `batch` spheres at start and as many again every
// `interval` after it (up to `end`): a pour of N spheres every dt. A
// `mass_rate` feed owes mass: the next sphere is due once the mass inserted
// so far plus its own would not exceed mass_rate (t - start). Its size is
// drawn in advance (and kept if it finds no spot, so crowding does not bias
// the sizes), which keeps the inserted mass within one sphere of the
// request at all times; counting spheres at mass_rate / mean mass would let
// the mass wander by the spread of the sphere masses times sqrt(count).
// For one size both are the same and the count is used.
//
// Through a face: the face is a rectangle (centre, unit normal pointing the
// way the spheres move, two in-plane half sizes along in-plane unit axes).
// Each sphere's centre is drawn uniformly on the rectangle, at least the
// largest radius of the distribution inside its edges, and placed one of its
// own radii (plus 1e-6 of it, so that a wall in the face's plane does not
// count as touched) downstream of the face: it has just passed through. A
// position that overlaps something is redrawn, as in a region. Spheres from
// earlier steps have moved on at the feed velocity (its component along the
// normal must be positive), making room for the next ones.
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "dem/particles.hpp"
#include "dem/mesh_walls.hpp"
#include "dem/size_distribution.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct InsertionFace {
  Vec3 center;
  Vec3 normal;   // unit, the direction the spheres move in
  Vec3 axis_u;   // unit, in the face's plane; the other axis is normal x axis_u
  double half_u = 0.0, half_v = 0.0;
};

// A cylindrical region: the solid of radius `radius` around the axis from
// `base` along the unit `axis` for `length`, less the core of radius
// `inner_radius` (0: none; > 0: an annulus, as a pour around a pipe).
// Centres are drawn uniformly in its volume, the largest sphere radius
// inside every face: axially in [m, length - m], radially in
// [inner_radius + m, radius - m] (from 0 without a core), m that radius.
struct InsertionCylinder {
  Vec3 base;
  Vec3 axis;
  double length = 0.0;
  double radius = 0.0, inner_radius = 0.0;
  double volume() const { return 3.14159265358979323846 * (radius * radius - inner_radius * inner_radius) * length; }
};

struct InsertionSpec {
  int material = 0;
  SizeDistribution size;  // diameters of the inserted spheres
  double density = 0.0;
  Vec3 lo, hi;            // region the centres are drawn from (shrunk by the largest radius)
  std::optional<InsertionCylinder> cylinder;  // set: this region instead of lo..hi
  std::optional<InsertionFace> face;  // set: feed through this face instead of into a region
  Vec3 velocity;          // of every inserted sphere
  long count = 0;         // > 0: insert this many at `start` (regions only)
  double rate = 0.0;      // > 0: particles per second from `start` to `end`
  double mass_rate = 0.0; // > 0: kg/s instead (then `rate` is only the mean particle rate)
  long batch = 0;         // > 0: this many at `start` and every `interval` after it (regions only)
  double interval = 0.0;
  double start = 0.0, end = 1e300;
  std::uint64_t seed = 1;
};

class Inserter {
 public:
  // Throws std::invalid_argument for a spec it cannot honour.
  explicit Inserter(const InsertionSpec& spec);

  // How many spheres should exist by time t: floor(rate (t - start)), or the
  // count once t >= start; for a mass feed, those inserted plus an estimate
  // of those owed (exact while it keeps up: then it is inserted()).
  long target(double t) const;
  bool due(double t) const;

  // Places the spheres due by t among `existing` (any order; only pos and
  // radius are read) without overlaps, with each other, the walls or the
  // mesh walls, ids from next_id on. Spheres that find no free spot in
  // `attempts` tries stay due for a later call (after ten such misses in a
  // row the call gives up). `largest_existing` >= 0 is the largest radius
  // of all spheres in the system: then `existing` need only hold those in
  // neighbourhood(largest_existing) (the DEM system gathers just those
  // from device memory); < 0: the largest of `existing`.
  HostParticles insert(double t, const HostParticles& existing, std::int64_t next_id,
                       const std::vector<Wall>& walls = {}, const MeshWalls* meshes = nullptr,
                       int attempts = 1000, double largest_existing = -1.0);
  // The box outside which no existing sphere (radius at most
  // largest_existing) can touch a sphere this inserter places.
  void neighbourhood(double largest_existing, Vec3& lo, Vec3& hi) const;

  long inserted() const { return inserted_; }
  double inserted_mass() const { return inserted_mass_; }
  const InsertionSpec& spec() const { return spec_; }
  // RNG, count, mass and the next sphere's radius, for checkpoints.
  std::string state() const;
  void set_state(const std::string& s);

 private:
  bool by_mass() const;
  double requested_mass(double t) const;
  double sphere_mass(double r) const;
  Vec3 draw_centre(double r);
  void placement_box(Vec3& lo, Vec3& hi) const;

  InsertionSpec spec_;
  std::mt19937_64 rng_;
  long inserted_ = 0;
  double inserted_mass_ = 0.0;
  double next_radius_ = 0.0;  // drawn in advance, see above
};

}  // namespace winnow
