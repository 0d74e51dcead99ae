// Chung & Ooi (2011) benchmark tests 1-4 (Granular Matter 13:643-656):
// head-on impacts against Hertz theory, restitution sweep, oblique impacts.
#include <gtest/gtest.h>

#include <cstdio>

#include "dem/material.hpp"
#include "dem_test_support.hpp"
#include "impact_record.hpp"

using namespace winnow;
using namespace winnow::test;
using winnow::validation::ValidationTable;

namespace {

// The impact against Hertz theory, and the theory against the published
// figures. Tolerances, from what limits each (2,000 steps a contact):
// * the peaks, 1e-5: the peak is sampled at the steps, and near it the
//   overlap goes as cos(pi (t - t_m) / t_c), so sampling misses at most
//   (pi / 4000)^2 / 2 = 3e-7 of it (measured: below 1e-7);
// * the duration, 2e-3: the touch and the parting are interpolated between
//   steps and the half-kicks shift them by about a step (measured 6.0e-4,
//   1.2 steps; 2e-3 is four steps);
// * the published figures, 0.2 %: half a unit of their last digit (274 um
//   is 0.18 % of one; measured at most 0.09 %).
// (The 1 % before all of this was a hundred times the error of the peaks.)
void expect_hertz(const std::string& name, const ImpactRecord& rec, const HertzImpact& h,
                  const HertzImpact& published) {
  const double peaks = 1e-5, duration = 2e-3, digits = 2e-3;
  ValidationTable t(name, {"max_overlap", "max_force", "duration", "hertz_max_overlap", "hertz_max_force",
                           "hertz_duration", "published_max_overlap", "published_max_force", "published_duration",
                           "tolerance_peaks", "tolerance_duration", "tolerance_published"});
  t.add({rec.max_overlap, rec.max_force, rec.t_end - rec.t_start, h.max_overlap, h.max_force, h.duration,
         published.max_overlap, published.max_force, published.duration, peaks, duration, digits});
  EXPECT_NEAR(rec.max_overlap, h.max_overlap, peaks * h.max_overlap);
  EXPECT_NEAR(rec.max_force, h.max_force, peaks * h.max_force);
  EXPECT_NEAR(rec.t_end - rec.t_start, h.duration, duration * h.duration);
  EXPECT_NEAR(h.max_overlap, published.max_overlap, digits * published.max_overlap);
  EXPECT_NEAR(h.max_force, published.max_force, digits * published.max_force);
  EXPECT_NEAR(h.duration, published.duration, digits * published.duration);
}

}  // namespace

// Test 1: two glass spheres, R = 10 mm, head-on at 10 m/s each (E 48 GPa,
// nu 0.20, rho 2800). Hertz: d_max 274 um, F_max 10.70 kN, t_c 40.4 us.
TEST(ChungOoi, Test1HeadOnSphereSphereMatchesHertz) {
  Scene s;
  s.materials.push_back(material(48e9, 0.20, 2800.0, 1.0, 0.0));
  const double r = 0.010, v = 10.0;
  s.add_sphere({-r - 1e-6, 0, 0}, {v, 0, 0}, r);
  s.add_sphere({r + 1e-6, 0, 0}, {-v, 0, 0}, r);
  const double m = sphere_mass(2800.0, r);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const HertzImpact h = hertz_impact(0.5 * m, 0.5 * r, e_star, 2.0 * v);
  s.settings.time_step = h.duration / 2000.0;
  DemSystem sys = s.make();
  ValidationTable curve("chung_ooi_1_curve", {"time", "overlap", "force"});
  const ImpactRecord rec = record_impact(sys, true, 10000, &curve);
  expect_hertz("chung_ooi_1", rec, h, {274e-6, 10.70e3, 40.4e-6});
  // Elastic: the spheres separate at the speed they met.
  EXPECT_NEAR(-rec.vel.x, v, 1e-3 * v);
}

// Test 2: aluminium sphere (E 70 GPa, nu 0.30, rho 2699), R = 0.1 m, onto a
// rigid plane at 0.2 m/s. Hertz: d_max 49.7 um, F_max 11.37 kN, t_c 0.732 ms.
TEST(ChungOoi, Test2SpherePlaneMatchesHertz) {
  Scene s;
  s.materials.push_back(material(70e9, 0.30, 2699.0, 1.0, 0.0));
  s.materials.push_back(rigid_like(s.materials[0]));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
  const double r = 0.1, v = 0.2;
  s.add_sphere({0, 0, r + 1e-7}, {0, 0, -v}, r);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[1]);
  EXPECT_NEAR(e_star, 70e9 / (1.0 - 0.09), 1e-6 * e_star);
  const HertzImpact h = hertz_impact(sphere_mass(2699.0, r), r, e_star, v);
  s.settings.time_step = h.duration / 2000.0;
  DemSystem sys = s.make();
  ValidationTable curve("chung_ooi_2_curve", {"time", "overlap", "force"});
  const ImpactRecord rec = record_impact(sys, false, 10000, &curve);
  expect_hertz("chung_ooi_2", rec, h, {49.7e-6, 11.37e3, 0.732e-3});
  EXPECT_NEAR(rec.vel.z, v, 1e-3 * v);
}

namespace {

// Rebound restitution of an alumina sphere (R 2.5 mm, E 380 GPa, nu 0.23,
// rho 4000) dropped normally onto an alumina plane at 3.9 m/s.
double rebound_restitution(double e_in, bool attractive) {
  Scene s;
  s.materials.push_back(material(380e9, 0.23, 4000.0, e_in, 0.0));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.settings.contact.allow_attraction = attractive;
  const double r = 2.5e-3, v = 3.9;
  s.add_sphere({0, 0, r + 1e-9}, {0, 0, -v}, r);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const HertzImpact h = hertz_impact(sphere_mass(4000.0, r), r, e_star, v);
  s.settings.time_step = h.duration / 2000.0;
  DemSystem sys = s.make();
  const ImpactRecord rec = record_impact(sys, false, 20000);
  return rec.vel.z / v;
}

// The same damped Hertz law for one degree of freedom, integrated by
// classical RK4 in dimensionless form (m = k = v0 = 1): a re-coding of the
// law, independent of the DEM's integrator, neighbour list and wall code but
// not of the law itself, so what it checks is consistency.
double reference_restitution(double e_in, bool attractive) {
  const double beta = damping_ratio(e_in);
  const double c = -2.0 * std::sqrt(5.0 / 6.0) * beta;
  auto acc = [&](double d, double v) {
    if (d <= 0.0) return 0.0;
    const double sn = 1.5 * std::sqrt(d);  // S_n / (4/3 E* sqrt R) = 1.5 sqrt(d)
    double f = std::pow(d, 1.5) + c * std::sqrt(sn) * v;
    if (!attractive && f < 0.0) f = 0.0;
    return -f;
  };
  const double h = 2e-5;
  double d = 0.0, v = 1.0;
  for (long k = 0; k < 10000000; ++k) {
    const double k1d = v, k1v = acc(d, v);
    const double k2d = v + 0.5 * h * k1v, k2v = acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v);
    const double k3d = v + 0.5 * h * k2v, k3v = acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v);
    const double k4d = v + h * k3v, k4v = acc(d + h * k3d, v + h * k3v);
    d += h * (k1d + 2 * k2d + 2 * k3d + k4d) / 6.0;
    v += h * (k1v + 2 * k2v + 2 * k3v + k4v) / 6.0;
    if (d <= 0.0 && k > 10) return -v;
  }
  return NAN;
}

}  // namespace

// Test 3: restitution sweep. With the default non-attractive normal force the
// rebound exceeds the input at low e (the clipped tail of the damping force no
// longer pulls): expected e_out = 0.253/0.397/0.550/0.718/0.902 for
// e_in = 0.1/0.3/0.5/0.7/0.9. A consistency test (hence its name): both the
// RK4 reference and the tabulated values (docs/verification-references.md)
// integrate the same law, so they check the DEM's integration of it, not
// the law. The law is checked against what it is meant to give by the
// attractive case below (e_out = e_in, the restitution the damping
// coefficient is chosen for).
TEST(ChungOoi, ConsistencyTest3RestitutionSweepNonAttractiveMatchesTheLawByRk4) {
  const double e_in[] = {0.1, 0.3, 0.5, 0.7, 0.9, 1.0};
  const double expected[] = {0.253, 0.397, 0.550, 0.718, 0.902, 1.0};
  ValidationTable t("chung_ooi_3_clipped", {"e_in", "e_out", "rk4_reference", "tabulated", "tolerance"});
  for (int k = 0; k < 6; ++k) {
    const double e = rebound_restitution(e_in[k], false);
    const double ref = reference_restitution(e_in[k], false);
    t.add({e_in[k], e, ref, expected[k], 0.01});
    EXPECT_NEAR(e, ref, 0.01 * ref) << "e_in = " << e_in[k];
    EXPECT_NEAR(e, expected[k], 0.01 * expected[k]) << "e_in = " << e_in[k];
  }
}

// With the attractive tail kept the rebound is the input restitution, what
// the damping coefficient is chosen for. Within 3e-3: the step's error
// grows as the damping does (measured 1.1e-3 at e = 0.1, below 2e-4 from
// e = 0.3 up); the 1 % before was nine times the worst.
TEST(ChungOoi, Test3RestitutionSweepWithAttractionEqualsInput) {
  ValidationTable t("chung_ooi_3_attractive", {"e_in", "e_out", "tolerance"});
  for (double e_in : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double e = rebound_restitution(e_in, true);
    t.add({e_in, e, 3e-3});
    EXPECT_NEAR(e, e_in, 3e-3 * e_in) << "e_in = " << e_in;
    EXPECT_NEAR(reference_restitution(e_in, true), e_in, 1e-3 * e_in);
  }
}

namespace {

struct Oblique {
  double tangential_restitution;  // v_t' / v_t of the centre
  double spin;                    // rebound angular velocity about the axis of the tangential impulse
  double vt_in, vt_out;
};

// Test 4 set-up: alumina sphere (R 2.5 mm) at 3.9 m/s onto an alumina plane,
// incidence theta from the normal, mu = 0.092, e = 0.98.
Oblique oblique_impact(double theta_deg) {
  Scene s;
  s.materials.push_back(material(380e9, 0.23, 4000.0, 0.98, 0.092));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  const double r = 2.5e-3, v = 3.9, th = theta_deg * pi / 180.0;
  s.add_sphere({0, 0, r + 1e-9}, {v * std::sin(th), 0, -v * std::cos(th)}, r);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const HertzImpact h = hertz_impact(sphere_mass(4000.0, r), r, e_star, v * std::cos(th));
  s.settings.time_step = h.duration / 2000.0;
  DemSystem sys = s.make();
  const ImpactRecord rec = record_impact(sys, false, 20000);
  return {rec.vel.x / (v * std::sin(th)), rec.omega.y, v * std::sin(th), rec.vel.x};
}

}  // namespace

// Test 4, sliding regime (theta > atan(3.5 mu (1+e)) = 32.5 deg): rigid-body
// theory e_t = 1 - mu (1+e) cot(theta), |w'| = 5 mu (1+e) v cos(theta) / (2R)
// (at 50 deg: 0.847 and 457 rad/s), within 1e-3: rigid-body theory leaves
// out the contact's brief sticking phase while the Mindlin spring loads
// (measured: at most 6e-5, at 40 deg; the 1 % before was 170 times it).
// Also against Kharaz et al. (2001) measurements, within 2 % (their
// scatter).
TEST(ChungOoi, Test4ObliqueSlidingRegimeMatchesTheory) {
  const double mu = 0.092, e = 0.98, v = 3.9, r = 2.5e-3;
  const double angles[] = {40, 50, 60, 70, 80, 85};
  const double kharaz_et[] = {0.781, 0.845, 0.893, 0.932, 0.966, 0.983};
  ValidationTable t("chung_ooi_4_sliding", {"angle_deg", "e_t", "spin", "theory_e_t", "theory_spin", "kharaz_e_t",
                                            "tolerance_theory", "tolerance_kharaz"});
  for (int k = 0; k < 6; ++k) {
    const double th = angles[k] * pi / 180.0;
    const Oblique o = oblique_impact(angles[k]);
    const double et = 1.0 - mu * (1.0 + e) / std::tan(th);
    const double w = 5.0 * mu * (1.0 + e) * v * std::cos(th) / (2.0 * r);
    t.add({angles[k], o.tangential_restitution, o.spin, et, w, kharaz_et[k], 1e-3, 0.02});
    EXPECT_NEAR(o.tangential_restitution, et, 1e-3 * et) << angles[k] << " deg";
    EXPECT_NEAR(o.spin, w, 1e-3 * w) << angles[k] << " deg";
    EXPECT_NEAR(o.tangential_restitution, kharaz_et[k], 0.02 * kharaz_et[k]) << angles[k] << " deg";
  }
}

// Test 4, sticking regime (small theta): the contact does not slide
// throughout, so the friction impulse stays below mu (1+e) m v_n: e_t is
// above and the spin below the sliding values; the Mindlin spring then
// governs, and Kharaz et al. (2001) measured e_t = 0.948/0.687/0.624/0.616 and
// |w'| = 19/213/378/511 rad/s at 5/10/15/20 deg (e_t within 3%, spin within 6%
// at 10-20 deg). At every angle the angular momentum about the contact point
// is conserved: w' = (5/2)(v_t - v_t')/R.
TEST(ChungOoi, Test4ObliqueStickingRegimeAndAngularMomentum) {
  const double mu = 0.092, e = 0.98, v = 3.9, r = 2.5e-3;
  const double kharaz_et[] = {0.948, 0.687, 0.624, 0.616}, kharaz_spin[] = {19, 213, 378, 511};
  ValidationTable t("chung_ooi_4_all", {"angle_deg", "e_t", "spin", "sliding_e_t", "sliding_spin"});
  for (double deg : {5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 85.0}) {
    const double th = deg * pi / 180.0;
    const Oblique o = oblique_impact(deg);
    const double w_from_momentum = 2.5 * (o.vt_in - o.vt_out) / r;
    t.add({deg, o.tangential_restitution, o.spin, 1.0 - mu * (1.0 + e) / std::tan(th),
           5.0 * mu * (1.0 + e) * v * std::cos(th) / (2.0 * r)});
    std::printf("  theta %4.0f deg: e_t %.4f (sliding theory %.4f), spin %.1f rad/s (sliding theory %.1f)\n", deg,
                o.tangential_restitution, 1.0 - mu * (1.0 + e) / std::tan(th), o.spin,
                5.0 * mu * (1.0 + e) * v * std::cos(th) / (2.0 * r));
    EXPECT_NEAR(o.spin, w_from_momentum, 1e-6 * std::fabs(w_from_momentum) + 1e-9) << deg << " deg";
    if (deg <= 20.0) {
      EXPECT_GT(o.tangential_restitution, 1.0 - mu * (1.0 + e) / std::tan(th)) << deg << " deg";
      EXPECT_LT(o.spin, 5.0 * mu * (1.0 + e) * v * std::cos(th) / (2.0 * r)) << deg << " deg";
      EXPECT_GT(o.spin, 0.0) << deg << " deg";
      const int k = int(deg / 5.0 + 0.5) - 1;
      EXPECT_NEAR(o.tangential_restitution, kharaz_et[k], 0.03 * kharaz_et[k]) << deg << " deg";
      if (deg >= 10.0) {
        EXPECT_NEAR(o.spin, kharaz_spin[k], 0.06 * kharaz_spin[k]) << deg << " deg";
      }
    }
  }
}
