#include "formats/instability_advice.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace winnow {

namespace {

// A sphere may move this fraction of the smallest radius per step before
// the case's own values, not the time step, are named as the cause. Contact
// detection and the half-skin rebuild rule assume motion per step far below
// a radius; one tenth is already well past what a sound case has (none of
// the bundled cases reaches it: InstabilityAdvice.NoBundledCaseHasACause).
constexpr double kRadiusFractionPerStep = 0.1;

// |v| without overflow for components near the largest double (hypot
// does not square them): an absurd value is reported as given, not as inf.
double magnitude(Vec3 v) { return std::hypot(v.x, v.y, v.z); }

struct Speed {
  double value = 0.0;
  std::string where;
};

// The largest extent of the particles' bounding box: the lever arm of a
// rotating wall's surface speed, as far as the particles reach.
double particle_extent(const HostParticles& p) {
  if (p.size() == 0) return 0.0;
  Vec3 lo = p.pos[0], hi = p.pos[0];
  for (const Vec3& x : p.pos) {
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  }
  return norm(hi - lo);
}

Speed fastest_speed(const DemCase& c) {
  Speed s;
  const auto consider = [&](double v, const std::string& where) {
    if (!(v <= s.value)) s = {v, where};  // a non-finite speed wins too
  };
  for (std::size_t i = 0; i < c.particles.size(); ++i)
    consider(magnitude(c.particles.vel[i]), "an initial particle velocity ([[particles]] or [[lattice]] velocity)");
  for (std::size_t k = 0; k < c.settings.insertions.size(); ++k)
    consider(magnitude(c.settings.insertions[k].velocity), fmt::format("[[insertion]] {} velocity", k + 1));
  const double lever = particle_extent(c.particles);
  for (std::size_t w = 0; w < c.walls.size(); ++w) {
    const RigidMotion& m = c.walls[w].motion;
    const int table = w < c.wall_table.size() ? c.wall_table[w] : int(w + 1);
    consider(magnitude(m.velocity) + magnitude(m.omega) * lever,
             fmt::format("[[wall]] {} motion (velocity, or angular_velocity times the bed's extent)", table));
  }
  for (std::size_t k = 0; k < c.settings.meshes.size(); ++k) {
    const RigidMotion& m = c.settings.meshes[k].motion;
    consider(magnitude(m.velocity) + magnitude(m.omega) * lever,
             fmt::format("[[mesh]] {} motion (velocity, or angular_velocity times the bed's extent)", k + 1));
  }
  return s;
}

double smallest_radius_of(const DemCase& c) {
  double r = INFINITY;
  for (double x : c.particles.radius) r = std::min(r, x);
  for (const InsertionSpec& ins : c.settings.insertions) r = std::min(r, ins.size.min_radius());
  return r;
}

}  // namespace

CaseMotion case_motion(const DemCase& c) {
  const Speed v = fastest_speed(c);
  return {smallest_radius_of(c), v.value, v.where};
}

std::string instability_cause(const DemCase& c, const CaseMotion& m, double gas_speed) {
  const double dt = c.settings.time_step, r = m.smallest_radius;
  if (!(r > 0.0) || !std::isfinite(r)) return "";
  const double allowed = kRadiusFractionPerStep * r;
  const double g = magnitude(c.settings.gravity), fall = g * dt * dt;
  if (!(fall <= allowed))
    return fmt::format(
        "the likely cause is [simulation] gravity: |g| = {:.3g} m/s^2 moves a sphere at rest {:.3g} m in one step "
        "(|g| dt^2 with dt = {:.3g} s), {:.3g} times the smallest radius {:.3g} m; check the value (Earth's is "
        "9.81 m/s^2) rather than the time step",
        g, fall, dt, fall / r, r);
  if (!(gas_speed * dt <= allowed))
    return fmt::format(
        "the likely cause is the gas velocity the CFD side sent: up to {:.3g} m/s, which the drag pulls the spheres "
        "towards, moves a sphere {:.3g} m in one DEM step (dt = {:.3g} s), {:.3g} times the smallest radius {:.3g} m; "
        "check the CFD side's velocity field (its inlet, its own stability) rather than the DEM time step",
        gas_speed, gas_speed * dt, dt, gas_speed * dt / r, r);
  const Speed v{m.fastest, m.fastest_where};
  if (!(v.value * dt <= allowed))
    return fmt::format(
        "the likely cause is {}: {:.3g} m/s moves a sphere {:.3g} m in one step (dt = {:.3g} s), {:.3g} times the "
        "smallest radius {:.3g} m; check the value, or, if it is meant, use a time step below {:.3g} s",
        v.where, v.value, v.value * dt, dt, v.value * dt / r, r, allowed / v.value);
  return "";
}

std::string instability_advice(const DemCase& c, const CaseMotion& m, double gas_speed) {
  const std::string cause = instability_cause(c, m, gas_speed);
  if (!cause.empty()) return cause;
  const double dt = c.settings.time_step;
  return fmt::format(
      "the time step {:.4g} s is {:.0f}% of the Rayleigh time {:.4g} s; reduce [simulation] time_step or "
      "rayleigh_fraction, or check for particles created overlapping each other or a wall",
      dt, 100.0 * dt / c.rayleigh_time, c.rayleigh_time);
}

}  // namespace winnow
