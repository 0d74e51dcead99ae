#pragma once
// Insertion of new spheres into a box region: all at once (a random fill to
// a count) or continuously at a rate, each placed at a random spot where it
// overlaps no sphere already there. Host code; the DEM system appends what
// it returns.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace winnow {

struct InsertionSpec {
  int material = 0;
  double radius = 0.0, density = 0.0;
  Vec3 lo, hi;         // region the centres are drawn from (shrunk by the radius)
  Vec3 velocity;       // of every inserted sphere
  long count = 0;      // > 0: insert this many at `start`
  double rate = 0.0;   // > 0: particles per second from `start` to `end`
  double start = 0.0, end = 1e300;
  std::uint64_t seed = 1;
};

class Inserter {
 public:
  explicit Inserter(const InsertionSpec& spec);

  // How many spheres should exist by time t (floor(rate (t - start)), or the
  // count once t >= start).
  long target(double t) const;
  bool due(double t) const { return target(t) > inserted_; }

  // Places up to target(t) - inserted() new spheres among `existing` (any
  // order) without overlaps, with each other or with the walls, ids from
  // next_id on. Spheres that find no free spot in `attempts` tries stay due
  // for a later call (after ten such misses in a row the call gives up).
  HostParticles insert(double t, const HostParticles& existing, std::int64_t next_id,
                       const std::vector<Wall>& walls = {}, int attempts = 1000);

  long inserted() const { return inserted_; }
  const InsertionSpec& spec() const { return spec_; }
  // RNG and count, for checkpoints.
  std::string state() const;
  void set_state(const std::string& s);

 private:
  InsertionSpec spec_;
  std::mt19937_64 rng_;
  long inserted_ = 0;
};

}  // namespace winnow
