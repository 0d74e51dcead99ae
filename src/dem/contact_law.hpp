#pragma once
// Hertz–Mindlin contact law (and the linear spring-dashpot beside it) with
// Coulomb-limited tangential history and rolling resistance, for particle–particle and particle–wall contacts alike
// (a wall is a partner of infinite radius and mass). Plain inline functions:
// kernels on both back ends call them, and so can host code and tests.
//
// Normal:      F_n = (4/3) E* sqrt(R* d) d - g_n v_n,   S_n = 2 E* sqrt(R* d)
// Tangential:  F_t = -S_t xi - g_t v_t,                  S_t = 8 G* sqrt(R* d)
// Damping:     g_{n,t} = -2 sqrt(5/6) beta sqrt(S_{n,t} m*),  beta = ln e / sqrt(ln^2 e + pi^2)
// (Tsuji et al. 1992; Di Renzo & Di Maio 2004; as implemented by LIGGGHTS and EDEM.)
// The tangential spring xi is rotated into the current contact plane each step;
// when |F_t| would exceed mu |F_n| the force is truncated to the Coulomb limit
// and the spring reset to match it, so |F_t| <= mu |F_n| always holds.
#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/pair_properties.hpp"

namespace winnow {

enum class RollingModel : int {
  none = 0,
  constant_torque = 1,  // CDT: M = -mu_r R* |F_n| w_r/|w_r| (Zhou et al. 1999; Ai et al. 2011 model A)
  elastic_plastic = 2,  // EPSD: spring-dashpot capped at mu_r R* |F_n| (Ai et al. 2011 model C)
};

struct ContactSettings {
  RollingModel rolling = RollingModel::none;
  // false (default): the normal force is clipped at zero, so a separating
  // contact never pulls the spheres together. true: the damped force may turn
  // attractive, which reproduces the input restitution exactly.
  bool allow_attraction = false;
  // EPSD dashpot: C_r = eta_r * 2 sqrt(I_r k_r) (Ai et al. 2011, Eq. 16).
  double rolling_damping = 0.3;
  // The normal force of the rolling limit M_max = mu_r R* F: false (default),
  // the whole normal force |F_n|, damping included (Ai et al. 2011, Eq. 9
  // with F_n the contact force); true, its elastic part k_n delta only, as
  // LIGGGHTS' `rolling_friction cdt` takes it. They agree at rest and differ
  // while a contact is loaded or unloaded (impacts).
  bool rolling_limit_elastic = false;
};

// What one contact looks like this step, seen from body i.
struct ContactGeometry {
  Vec3 normal;          // unit, from partner j towards i
  double overlap;       // > 0 when touching
  Vec3 contact_velocity;  // velocity of i's contact point relative to j's
  Vec3 relative_omega;    // w_i - w_j
  double r_eff;           // R* = R_i R_j / (R_i + R_j); R_i for a wall
  double m_eff;           // m* ; m_i for a wall
  // I_r = 1/(1/a_i + 1/a_j) of Ai et al. (2011), Eq. 17, with a = I + m r^2
  // (a_j = infinity for a wall); only the elastic-plastic model needs it.
  double inertia_i, inertia_j;
};

// Springs carried from step to step while a contact lasts.
struct ContactHistory {
  Vec3 shear;         // tangential spring displacement xi
  Vec3 rolling_torque;  // EPSD spring torque
};

struct ContactForce {
  Vec3 normal_force;      // on i
  Vec3 tangential_force;  // on i, applied at i's contact point
  Vec3 rolling_torque;    // on i (j receives the opposite)
  double normal_magnitude;
};

WINNOW_HD_INLINE Vec3 rotate_into_plane(Vec3 v, Vec3 n) {
  const double before = norm2(v);
  Vec3 r = v - dot(v, n) * n;
  const double after = norm2(r);
  if (after > 0.0 && before > 0.0) r = sqrt(before / after) * r;
  return r;
}

WINNOW_HD_INLINE Vec3 tangential_force(const ContactGeometry& g, const PairProperties& p, double stiffness,
                                       double damping, double normal_magnitude, Vec3 vt, double dt,
                                       Vec3& shear) {
  shear = rotate_into_plane(shear, g.normal);
  shear += dt * vt;
  Vec3 ft = -stiffness * shear - damping * vt;
  const double magnitude = norm(ft);
  const double limit = p.friction * fabs(normal_magnitude);
  if (magnitude > limit) {
    // Sliding: the whole force (spring and dashpot) sits on the Coulomb limit
    // and the spring is reset to what that force implies (as LAMMPS does).
    ft = (limit / magnitude) * ft;
    shear = stiffness > 0.0 ? (-1.0 / stiffness) * (ft + damping * vt) : Vec3{};
  }
  return ft;
}

WINNOW_HD_INLINE Vec3 rolling_torque(const ContactGeometry& g, const PairProperties& p,
                                     const ContactSettings& s, double kn_secant, double normal_magnitude,
                                     double dt, Vec3& spring) {
  const Vec3 wr = g.relative_omega - dot(g.relative_omega, g.normal) * g.normal;
  const double normal_force = s.rolling_limit_elastic ? kn_secant * g.overlap : fabs(normal_magnitude);
  const double limit = p.rolling_friction * g.r_eff * normal_force;
  if (s.rolling == RollingModel::constant_torque) {
    const double w = norm(wr);
    return w > 0.0 ? (-limit / w) * wr : Vec3{};
  }
  if (s.rolling == RollingModel::elastic_plastic) {
    // Ai et al. (2011), Eqs. 13-17: k_r = 2.25 k_n mu_r^2 R*^2 with k_n the
    // secant Hertz stiffness F_el/overlap.
    const double kr = 2.25 * kn_secant * p.rolling_friction * p.rolling_friction * g.r_eff * g.r_eff;
    const double rolling_inertia = g.inertia_j > 0.0 ? g.inertia_i * g.inertia_j / (g.inertia_i + g.inertia_j)
                                                     : g.inertia_i;
    const double cr = s.rolling_damping * 2.0 * sqrt(rolling_inertia * kr);
    spring = rotate_into_plane(spring, g.normal);
    spring -= (kr * dt) * wr;
    Vec3 m = spring - cr * wr;
    const double magnitude = norm(m);
    if (magnitude > limit) {
      // Fully mobilised: the torque sits on the plastic limit.
      m = (limit / magnitude) * m;
      spring = m + cr * wr;
    }
    return m;
  }
  return Vec3{};
}

// What both normal laws share, given their normal stiffness (secant: F_el
// = kn overlap), tangential stiffness and dashpots: the normal force (clipped
// at zero unless attraction is allowed), the tangential history and the
// rolling resistance. Updates the history springs.
WINNOW_HD_INLINE ContactForce spring_dashpot_contact(const ContactGeometry& g, const PairProperties& p,
                                                     const ContactSettings& s, double dt, ContactHistory& h,
                                                     double kn, double kt, double gn, double gt) {
  const double vn = dot(g.contact_velocity, g.normal);
  const Vec3 vt = g.contact_velocity - vn * g.normal;
  double fn = kn * g.overlap - gn * vn;
  if (!s.allow_attraction && fn < 0.0) fn = 0.0;

  ContactForce out;
  out.normal_magnitude = fn;
  out.normal_force = fn * g.normal;
  out.tangential_force = tangential_force(g, p, kt, gt, fn, vt, dt, h.shear);
  out.rolling_torque = rolling_torque(g, p, s, kn, fn, dt, h.rolling_torque);
  return out;
}

// Forces of one touching contact (overlap > 0); updates the history springs.
WINNOW_HD_INLINE ContactForce hertz_mindlin(const ContactGeometry& g, const PairProperties& p,
                                            const ContactSettings& s, double dt, ContactHistory& h) {
  const double sqrt_rd = sqrt(g.r_eff * g.overlap);
  const double kn = (4.0 / 3.0) * p.e_star * sqrt_rd;  // secant: F_el = kn * overlap
  const double st = 8.0 * p.g_star * sqrt_rd;
  // g_n = -2 sqrt(5/6) beta sqrt(S_n m*) with S_n = 2 E* sqrt(R* d); likewise g_t.
  const double root = sqrt(g.m_eff * sqrt_rd);
  return spring_dashpot_contact(g, p, s, dt, h, kn, st, p.normal_damping_factor * root,
                                p.tangential_damping_factor * root);
}

// Linear spring-dashpot (Cundall & Strack 1979; the model of Amritkar et
// al. 2014 that He et al. 2020 compare with), same tangential history and
// rolling resistance as above:
//   F_n = k_n d - g_n v_n,  F_t = -k_t xi - g_t v_t,  g = -2 beta sqrt(k m*),
// k_n given per pair, k_t = 2/7 k_n (PairProperties). With attraction
// allowed the rebound restitution is exactly e and the contact lasts
// pi / omega_d, omega_d = sqrt(k_n/m* - (g_n / 2m*)^2).
WINNOW_HD_INLINE ContactForce linear_spring_dashpot(const ContactGeometry& g, const PairProperties& p,
                                                    const ContactSettings& s, double dt, ContactHistory& h) {
  const double root = sqrt(g.m_eff);
  return spring_dashpot_contact(g, p, s, dt, h, p.normal_stiffness, p.tangential_stiffness,
                                p.normal_damping_factor * root, p.tangential_damping_factor * root);
}

// The pair's normal law (PairProperties::normal_model). A case's pairs
// mostly share one, so the branch is predicted; the settled-bed benchmark
// measures what it costs (docs/performance.md).
WINNOW_HD_INLINE ContactForce contact_force(const ContactGeometry& g, const PairProperties& p,
                                            const ContactSettings& s, double dt, ContactHistory& h) {
  if (p.normal_model == NormalModel::linear) return linear_spring_dashpot(g, p, s, dt, h);
  return hertz_mindlin(g, p, s, dt, h);
}

// Elastic energy stored in a Hertz contact: (8/15) E* sqrt(R*) d^(5/2).
WINNOW_HD_INLINE double hertz_elastic_energy(double e_star, double r_eff, double overlap) {
  return (8.0 / 15.0) * e_star * sqrt(r_eff) * overlap * overlap * sqrt(overlap);
}

// Elastic energy of a contact of either law: Hertz's, or k_n d^2 / 2.
WINNOW_HD_INLINE double contact_elastic_energy(const PairProperties& p, double r_eff, double overlap) {
  if (p.normal_model == NormalModel::linear) return 0.5 * p.normal_stiffness * overlap * overlap;
  return hertz_elastic_energy(p.e_star, r_eff, overlap);
}

}  // namespace winnow
