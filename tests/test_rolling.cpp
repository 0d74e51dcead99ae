// Rigid-body checks of friction and rolling resistance for a sphere on a plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "validation_table.hpp"

using namespace winnow;
using namespace winnow::test;
using winnow::validation::ValidationTable;

namespace {

constexpr double g = 9.81;
constexpr double radius = 5e-3;

// A sphere (R 5 mm, rho 2500, E 1e8 Pa, nu 0.3, e 0.5) resting on the plane
// z = 0 at its static Hertz overlap, so it starts without bouncing.
Scene resting_sphere(double mu, double mu_r, RollingModel model, Vec3 vel, Vec3 omega, Vec3 gravity) {
  Scene s;
  s.materials.push_back(material(1e8, 0.3, 2500.0, 0.5, mu, mu_r));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.settings.gravity = gravity;
  s.settings.contact.rolling = model;
  const double m = sphere_mass(2500.0, radius);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const double overlap = std::pow(3.0 * m * (-gravity.z) / (4.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  s.add_sphere({0, 0, radius - overlap}, vel, radius, 0, omega);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], radius);
  return s;
}

}  // namespace

// Sliding without spin at v0 with friction mu: pure rolling at 5/7 v0 after
// t = 2 v0 / (7 mu g), having travelled 12 v0^2 / (49 mu g). Within 3e-3:
// rolling is detected when the contact point's slip falls to 1e-3 v0,
// which it does 1e-3 v0 / (3.5 mu g) early, 1e-3 of t (measured: time
// -1.0e-3, speed +4e-4, distance -8e-4); the 1 % before was ten times that.
TEST(Rolling, SlidingSphereReachesPureRollingAtFiveSevenths) {
  const double mu = 0.3, v0 = 1.0;
  Scene s = resting_sphere(mu, 0.0, RollingModel::none, {v0, 0, 0}, {}, {0, 0, -g});
  DemSystem sys = s.make();
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  double t_hit = -1.0, v_hit = 0.0, x_hit = 0.0;
  HostParticles p = sys.particles_by_id();
  double slip_prev = p.vel[0].x - radius * p.omega[0].y, t_prev = 0.0, x_prev = p.pos[0].x, v_prev = v0;
  while (sys.time() < 2.0 * t_roll) {
    sys.step();
    p = sys.particles_by_id();
    const double slip = p.vel[0].x - radius * p.omega[0].y;  // contact-point speed
    if (slip <= 1e-3 * v0 && slip_prev > 1e-3 * v0) {
      const double f = (slip_prev - 1e-3 * v0) / (slip_prev - slip);
      t_hit = t_prev + f * (sys.time() - t_prev);
      v_hit = v_prev + f * (p.vel[0].x - v_prev);
      x_hit = x_prev + f * (p.pos[0].x - x_prev);
      break;
    }
    slip_prev = slip;
    t_prev = sys.time();
    x_prev = p.pos[0].x;
    v_prev = p.vel[0].x;
  }
  ASSERT_GT(t_hit, 0.0) << "never reached rolling";
  {
    ValidationTable t("sliding_to_rolling", {"time", "theory_time", "speed", "theory_speed", "distance",
                                             "theory_distance", "tolerance"});
    t.add({t_hit, t_roll, v_hit, 5.0 / 7.0 * v0, x_hit, 12.0 * v0 * v0 / (49.0 * mu * g), 3e-3});
  }
  EXPECT_NEAR(t_hit, t_roll, 3e-3 * t_roll);
  EXPECT_NEAR(v_hit, 5.0 / 7.0 * v0, 3e-3 * 5.0 / 7.0 * v0);
  const double x_roll = 12.0 * v0 * v0 / (49.0 * mu * g);
  EXPECT_NEAR(x_hit, x_roll, 3e-3 * x_roll);
  // And it keeps rolling at that speed (no rolling resistance).
  sys.run(long(0.05 / sys.time_step()));
  p = sys.particles_by_id();
  EXPECT_NEAR(p.vel[0].x, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
}

namespace {

// Rolls a sphere from pure rolling at v0 until it stops; returns the distance.
double rolling_stop_distance(RollingModel model, double mu_r, double v0, double* final_spin) {
  Scene s = resting_sphere(0.5, mu_r, model, {v0, 0, 0}, {0, v0 / radius, 0}, {0, 0, -g});
  DemSystem sys = s.make();
  const double t_stop = v0 / (5.0 / 7.0 * mu_r * g);
  HostParticles p = sys.particles_by_id();
  double stop = NAN;
  while (sys.time() < 3.0 * t_stop) {
    sys.step();
    p = sys.particles_by_id();
    if (std::isnan(stop) && p.vel[0].x <= 0.0) stop = p.pos[0].x;
  }
  *final_spin = p.omega[0].y;
  return stop;
}

}  // namespace

// Constant-torque rolling resistance M = mu_r R F_n: deceleration 5/7 mu_r g,
// stop after 7 v0^2 / (10 mu_r g). Within 1e-4: the deceleration is
// constant, which the integrator follows exactly, and the stop is found at
// the first step with v <= 0, at most one step's travel (under 1e-6 of the
// distance) late (measured 1e-6; the 2 % before was 20,000 times that).
TEST(Rolling, ConstantTorqueStopsAfterPredictedDistance) {
  const double mu_r = 0.05, v0 = 0.1;
  double spin = 0;
  const double x = rolling_stop_distance(RollingModel::constant_torque, mu_r, v0, &spin);
  const double expected = 7.0 * v0 * v0 / (10.0 * mu_r * g);
  ValidationTable("rolling_stop_constant_torque", {"distance", "theory_distance", "tolerance"}).add({x, expected, 1e-4});
  EXPECT_NEAR(x, expected, 1e-4 * expected);
}

// The elastic-plastic spring-dashpot model reaches the same plastic limit
// torque while rolling, so it stops after the same distance (1e-4, as above;
// its spring adds a few 1e-6 while it loads: measured 7e-6), and then
// comes to rest instead of chattering: |w| R < 1e-3 v0 afterwards.
TEST(Rolling, ElasticPlasticStopsAfterPredictedDistanceAndStaysAtRest) {
  const double mu_r = 0.05, v0 = 0.1;
  double spin = 0;
  const double x = rolling_stop_distance(RollingModel::elastic_plastic, mu_r, v0, &spin);
  const double expected = 7.0 * v0 * v0 / (10.0 * mu_r * g);
  ValidationTable("rolling_stop_elastic_plastic", {"distance", "theory_distance", "tolerance"}).add({x, expected, 1e-4});
  EXPECT_NEAR(x, expected, 1e-4 * expected);
  EXPECT_LT(std::fabs(spin) * radius, 1e-3 * v0);
}

namespace {

// Sphere released at rest under gravity tilted by alpha; returns x after t.
double slope_displacement(RollingModel model, double mu_r, double tan_alpha, double t) {
  const double a = std::atan(tan_alpha);
  Scene s = resting_sphere(0.5, mu_r, model, {}, {}, {g * std::sin(a), 0, -g * std::cos(a)});
  DemSystem sys = s.make();
  const double x0 = s.particles.pos[0].x;
  sys.run(long(t / sys.time_step()));
  return sys.particles_by_id().pos[0].x - x0;
}

}  // namespace

// On a slope with tan(alpha) < mu_r the rolling resistance holds the sphere
// (EPSD: it creeps only until the spring torque balances, < 1% of R); with
// tan(alpha) = 2 mu_r it rolls with a = 5/7 g (sin a - mu_r cos a), within 2%.
TEST(Rolling, SlopeHeldBelowAndRollsAboveRollingFriction) {
  const double mu_r = 0.05, t = 0.3;
  const double held = slope_displacement(RollingModel::elastic_plastic, mu_r, 0.5 * mu_r, t);
  EXPECT_LT(std::fabs(held), 0.01 * radius);
  for (RollingModel m : {RollingModel::constant_torque, RollingModel::elastic_plastic}) {
    const double alpha = std::atan(2.0 * mu_r);
    const double acc = 5.0 / 7.0 * g * (std::sin(alpha) - mu_r * std::cos(alpha));
    const double x = slope_displacement(m, mu_r, 2.0 * mu_r, t);
    EXPECT_NEAR(x, 0.5 * acc * t * t, 0.02 * 0.5 * acc * t * t) << "model " << int(m);
  }
}

// The rolling limit's normal force (`[contact] rolling_limit_force`): a CDT
// contact of two 4 mm spheres (the settled bed's material: E 1e7 Pa, nu 0.3,
// e 0.9, mu_r 0.01) at an overlap of 10 um, rolling at 10 rad/s, with the
// normal velocity -0.2 (loading), 0 and +0.2 m/s (unloading). "elastic":
// |M| = mu_r R* k_n delta with k_n delta = (4/3) E* sqrt(R*) delta^1.5, the
// Hertz force (LIGGGHTS' cdt), whatever the normal velocity. "normal": |M| =
// mu_r R* |F_n| with F_n the normal force the same contact applies, damping
// included: above the elastic limit while loading, below while unloading,
// equal at rest. Each to 1e-12 (a few roundings of the same products).
TEST(Rolling, LimitForceIsTheWholeOrTheElasticNormalForce) {
  const Material bead = material(1e7, 0.3, 2700.0, 0.9, 0.3, 0.01);
  const PairProperties p = combine(bead, bead, {}, 0, 0);
  const double r = 2e-3, r_eff = 0.5 * r, overlap = 1e-5;
  const double m = sphere_mass(2700.0, r);
  const double hertz = 4.0 / 3.0 * p.e_star * std::sqrt(r_eff) * std::pow(overlap, 1.5);
  for (double vn : {-0.2, 0.0, 0.2}) {
    ContactGeometry g;
    g.normal = {0, 0, 1};
    g.overlap = overlap;
    g.contact_velocity = {0, 0, vn};
    g.relative_omega = {10.0, 0, 0};
    g.r_eff = r_eff;
    g.m_eff = 0.5 * m;
    g.inertia_i = g.inertia_j = 0.4 * m * r * r + m * r * r;
    double torque[2], normal_force = 0.0;
    for (int elastic = 0; elastic < 2; ++elastic) {
      ContactSettings s;
      s.rolling_limit_elastic = elastic == 1;
      PairProperties cdt = p;
      cdt.rolling_model = RollingModel::constant_torque;
      ContactHistory h;
      const ContactForce f = contact_force(g, cdt, s, 1e-6, h);
      torque[elastic] = norm(f.rolling_torque);
      normal_force = f.normal_magnitude;
      EXPECT_LT(f.rolling_torque.x, 0.0);  // against the rolling
    }
    std::printf("  v_n %+.1f m/s: |M| %.6e (normal force %.6e N) vs %.6e (elastic %.6e N)\n", vn, torque[0],
                normal_force, torque[1], hertz);
    EXPECT_NEAR(torque[1], 0.01 * r_eff * hertz, 1e-12 * torque[1]) << vn;
    EXPECT_NEAR(torque[0], 0.01 * r_eff * std::fabs(normal_force), 1e-12 * torque[0]) << vn;
    if (vn < 0.0) {
      EXPECT_GT(torque[0], 1.01 * torque[1]);  // loading: damping adds to the limit
    } else if (vn == 0.0) {
      EXPECT_NEAR(torque[0], torque[1], 1e-12 * torque[1]);
    } else {
      EXPECT_LT(torque[0], 0.99 * torque[1]);  // unloading: it takes from it
    }
  }
}
