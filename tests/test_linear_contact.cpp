// The linear spring-dashpot normal law ([[pair]] normal_model = "linear";
// docs/dem-physics.md, "Normal force laws") against the damped linear
// oscillator it is: a sphere of mass m dropped normally onto a plane
// (m* = m) at v0 obeys m x'' + g x' + k x = 0 while it touches, with
// g = 2 zeta sqrt(k m), zeta = -beta(e). With attraction allowed the
// solution is exact: the contact lasts pi / omega_d, omega_d = omega
// sqrt(1 - zeta^2), omega = sqrt(k/m), and the sphere leaves at e v0.
//
// Tolerances, from the integrator's error at dt = t_c / 2000 (t_c = pi
// sqrt(m/k)). The position follows an undamped oscillator to (omega dt)^2
// / 24 ~ 1e-7 of the period. The dashpot adds first-order errors of size
// zeta omega dt = zeta pi / 2000 (<= 9e-4 here, zeta = 0.59 at e = 0.1): it
// sees the velocity of the half step (velocity Verlet), which acts as a
// mass lighter by g dt / 2, and its force starts and stops with a jump (-g v
// at zero overlap) that a step samples. The lighter mass alone predicts
// -2.2e-4 on the duration and -1.6e-3 on e at e = 0.1 (measured -2.1e-4,
// -1.4e-3) and a tenth of that at e = 0.9. So: the duration to 5e-4 and e
// to 3e-3, about twice the estimate at the heaviest damping; and, so that
// "exactly e" is a statement about the model and not about one step, the
// error stays within the first-order bound 2 zeta omega dt as dt shrinks.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/material.hpp"
#include "dem_test_support.hpp"
#include "impact_record.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double kRadius = 1e-3, kDensity = 2500.0, kStiffness = 1e4, kSpeed = 1.0;

struct LinearImpact {
  ImpactRecord record;
  double mass = 0.0, omega_d = 0.0;
};

LinearImpact drop_on_plane(double restitution, bool attractive, double steps_per_contact = 2000.0) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, kDensity, restitution, 0.0));
  PairOverride linear;
  linear.material_a = linear.material_b = 0;
  linear.linear_stiffness = kStiffness;
  s.overrides.push_back(linear);
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.settings.contact.allow_attraction = attractive;
  s.add_sphere({0, 0, kRadius + 1e-9}, {0, 0, -kSpeed}, kRadius);
  LinearImpact out;
  out.mass = kDensity * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius;
  const double omega = std::sqrt(kStiffness / out.mass), zeta = -damping_ratio(restitution);
  out.omega_d = omega * std::sqrt(1.0 - zeta * zeta);
  s.settings.time_step = linear_contact_duration(kStiffness, out.mass) / steps_per_contact;
  DemSystem sys = s.make();
  out.record = record_impact(sys, false, long(20 * steps_per_contact));
  return out;
}

}  // namespace

TEST(LinearContact, ImpactLastsPiOverOmegaDAndReboundsAtExactlyE) {
  for (double e : {0.1, 0.5, 0.9, 1.0}) {
    const LinearImpact i = drop_on_plane(e, true);
    const double duration = i.record.t_end - i.record.t_start;
    const double rebound = i.record.vel.z / kSpeed;
    std::printf("  e %.1f: contact %.6e s (pi/omega_d %.6e s, %+.1e), rebound %.6f (%+.1e)\n", e, duration,
                M_PI / i.omega_d, duration * i.omega_d / M_PI - 1.0, rebound, rebound / e - 1.0);
    EXPECT_NEAR(duration * i.omega_d / M_PI, 1.0, 5e-4) << "e " << e;
    EXPECT_NEAR(rebound / e, 1.0, 3e-3) << "e " << e;
  }
}

// The heaviest damping above at four steps: the restitution's error stays
// within the first-order bound 2 zeta omega dt = 2 zeta pi / N (N steps per
// t_c), so it vanishes with the step and the model's own restitution is
// exactly e. (Not a clean halving per halving: where the contact's start
// and end fall within a step decides the sign of the jumps' share.)
TEST(LinearContact, RestitutionErrorShrinksWithTheStep) {
  const double e = 0.1, zeta = -damping_ratio(e);
  for (double n : {1000.0, 2000.0, 4000.0, 8000.0}) {
    const double error = drop_on_plane(e, true, n).record.vel.z / kSpeed / e - 1.0;
    const double bound = 2.0 * zeta * M_PI / n;
    std::printf("  e 0.1, t_c/%.0f: rebound error %+.2e (bound %.2e)\n", n, error, bound);
    EXPECT_LT(std::fabs(error), bound) << n << " steps a contact";
  }
}
