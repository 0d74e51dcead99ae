#pragma once
// One impact, stepped and measured on particle 0 (the Chung & Ooi tests and
// the linear contact's): peak overlap and force, the contact's start and
// end (interpolated zero crossings of the overlap), the rebound.
#include <gtest/gtest.h>

#include <cmath>

#include "dem_test_support.hpp"
#include "validation_table.hpp"

namespace winnow::test {

// What one impact looked like, measured on particle 0.
struct ImpactRecord {
  double max_overlap = 0.0, max_force = 0.0;
  double t_start = -1.0, t_end = -1.0;  // linearly interpolated zero crossings of the overlap
  Vec3 vel, omega;                       // after separation
};

// Steps until particle 0 has touched and left its partner (another sphere of
// radius r1 when two_spheres, else the plane z = 0). `curve`, if given,
// gets a row (time, overlap, contact force) for every step in contact.
inline ImpactRecord record_impact(DemSystem& sys, bool two_spheres, long max_steps,
                                  validation::ValidationTable* curve = nullptr) {
  ImpactRecord rec;
  auto overlap_of = [&](const HostParticles& p) {
    if (two_spheres) return p.radius[0] + p.radius[1] - norm(p.pos[0] - p.pos[1]);
    return p.radius[0] - p.pos[0].z;
  };
  HostParticles p = sys.particles_by_id();
  double prev = overlap_of(p);
  double t_prev = sys.time();
  for (long s = 0; s < max_steps; ++s) {
    sys.step();
    p = sys.particles_by_id();
    const double ov = overlap_of(p);
    const double t = sys.time();
    if (ov > 0.0 && prev <= 0.0 && rec.t_start < 0.0) rec.t_start = t_prev + (t - t_prev) * (-prev) / (ov - prev);
    if (ov > 0.0) {
      rec.max_overlap = std::fmax(rec.max_overlap, ov);
      rec.max_force = std::fmax(rec.max_force, norm(p.force[0]));
      if (curve) curve->add({t, ov, norm(p.force[0])});
    }
    if (ov <= 0.0 && prev > 0.0) {
      rec.t_end = t_prev + (t - t_prev) * prev / (prev - ov);
      rec.vel = p.vel[0];
      rec.omega = p.omega[0];
      return rec;
    }
    prev = ov;
    t_prev = t;
  }
  ADD_FAILURE() << "the impact did not end within " << max_steps << " steps";
  return rec;
}

}  // namespace winnow::test
