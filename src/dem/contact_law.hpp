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
#include <cstddef>

#include "core/hd.hpp"
#include "core/vec3.hpp"
#include "dem/pair_properties.hpp"

namespace winnow {

struct ContactSettings {
  // The case's rolling model ([contact] rolling_resistance): every pair's
  // unless its [[pair]] names another (PairProperties::rolling_model).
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
  const double limit = p.friction * fabs(normal_magnitude);
  // Compared squared: a sticking contact (most of a packed bed's) then
  // takes no square root, which with the divisions bounds the pair
  // kernel's speed (docs/performance.md, 2026-12-24).
  if (norm2(ft) > limit * limit) {
    // Sliding: the whole force (spring and dashpot) sits on the Coulomb limit
    // and the spring is reset to what that force implies (as LAMMPS does).
    ft = (limit / norm(ft)) * ft;
    shear = stiffness > 0.0 ? (-1.0 / stiffness) * (ft + damping * vt) : Vec3{};
  }
  return ft;
}

// The sub-models every pair of a run shares, when they do: Hertz-Mindlin
// without cohesion and one rolling model. DemSystem resolves it once per
// run and the pair kernel is compiled for it, so its contacts make no
// choice of model; `any` chooses per contact (PairProperties).
enum class UniformLaw : int {
  any = -1,
  hertz_mindlin = 0,            // rolling none
  hertz_mindlin_cdt = 1,        // constant_torque
  hertz_mindlin_epsd = 2,       // elastic_plastic
};

// Rolling resistance of the pair's model (kRolling >= 0: that RollingModel,
// known at compile time). `kn_secant` is the normal stiffness the
// elastic-plastic spring scales with, `elastic_force` the elastic part of
// the normal force and `normal_magnitude` the whole of it.
template <int kRolling = -1>
WINNOW_HD_INLINE Vec3 rolling_torque(const ContactGeometry& g, const PairProperties& p,
                                     const ContactSettings& s, double kn_secant, double elastic_force,
                                     double normal_magnitude, double dt, Vec3& spring) {
  const RollingModel model = kRolling >= 0 ? RollingModel(kRolling) : p.rolling_model;
  if (model == RollingModel::none) return Vec3{};
  const Vec3 wr = g.relative_omega - dot(g.relative_omega, g.normal) * g.normal;
  const double normal_force = s.rolling_limit_elastic ? fabs(elastic_force) : fabs(normal_magnitude);
  const double limit = p.rolling_friction * g.r_eff * normal_force;
  if (model == RollingModel::constant_torque) {
    const double w = norm(wr);
    return w > 0.0 ? (-limit / w) * wr : Vec3{};
  }
  if (model == RollingModel::elastic_plastic) {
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

// One contact's normal law, evaluated: the elastic normal force, the
// stiffnesses and dashpot coefficients the rest of the contact uses, and
// the force the Coulomb limit scales with beside the normal force.
struct NormalLaw {
  double elastic_force;  // > 0 repulsive
  double kn;             // secant normal stiffness (the rolling spring scales with it)
  double kt, gn, gt;     // tangential stiffness, normal and tangential dashpots
  double friction_offset;  // added to F_n in the Coulomb limit (JKR: 2 F_c)
  bool clip;             // clip the damped normal force at zero (no attraction)
};

// What every normal law shares, given its NormalLaw: the damped normal
// force, the tangential history (unless the pair has none) and the rolling
// resistance. Updates the history springs. kRolling >= 0: the rolling
// model and Mindlin's tangential force, known at compile time.
template <int kRolling = -1>
WINNOW_HD_INLINE ContactForce spring_dashpot_contact(const ContactGeometry& g, const PairProperties& p,
                                                     const ContactSettings& s, double dt, ContactHistory& h,
                                                     const NormalLaw& law) {
  const double vn = dot(g.contact_velocity, g.normal);
  const Vec3 vt = g.contact_velocity - vn * g.normal;
  double fn = law.elastic_force - law.gn * vn;
  if (law.clip && fn < 0.0) fn = 0.0;

  ContactForce out;
  out.normal_magnitude = fn;
  out.normal_force = fn * g.normal;
  if (kRolling >= 0 || p.tangential_model == TangentialModel::mindlin)
    out.tangential_force = tangential_force(g, p, law.kt, law.gt, fn + law.friction_offset, vt, dt, h.shear);
  out.rolling_torque = rolling_torque<kRolling>(g, p, s, law.kn, law.elastic_force, fn, dt, h.rolling_torque);
  return out;
}

// Hertz-Mindlin's normal law (the header's formulas).
WINNOW_HD_INLINE NormalLaw hertz_law(const ContactGeometry& g, const PairProperties& p, const ContactSettings& s) {
  const double sqrt_rd = sqrt(g.r_eff * g.overlap);
  const double kn = (4.0 / 3.0) * p.e_star * sqrt_rd;  // secant: F_el = kn * overlap
  // g_n = -2 sqrt(5/6) beta sqrt(S_n m*) with S_n = 2 E* sqrt(R* d); likewise g_t.
  const double root = sqrt(g.m_eff * sqrt_rd);
  return {kn * g.overlap, kn, 8.0 * p.g_star * sqrt_rd, p.normal_damping_factor * root,
          p.tangential_damping_factor * root, 0.0, !s.allow_attraction};
}

// Linear spring-dashpot (Cundall & Strack 1979; the model of Amritkar et
// al. 2014 that He et al. 2020 compare with), same tangential history and
// rolling resistance as Hertz-Mindlin:
//   F_n = k_n d - g_n v_n,  F_t = -k_t xi - g_t v_t,  g = -2 beta sqrt(k m*),
// k_n given per pair, k_t = 2/7 k_n (PairProperties). With attraction
// allowed the rebound restitution is exactly e and the contact lasts
// pi / omega_d, omega_d = sqrt(k_n/m* - (g_n / 2m*)^2).
WINNOW_HD_INLINE NormalLaw linear_law(const ContactGeometry& g, const PairProperties& p, const ContactSettings& s) {
  const double root = sqrt(g.m_eff);
  return {p.normal_stiffness * g.overlap, p.normal_stiffness, p.tangential_stiffness,
          p.normal_damping_factor * root, p.tangential_damping_factor * root, 0.0, !s.allow_attraction};
}

// JKR (Johnson, Kendall & Roberts 1971) with surface energy gamma per
// surface (work of adhesion w = 2 gamma), as EDEM's "Hertz-Mindlin with
// JKR cohesion" writes it (docs/dem-physics.md, "JKR cohesion"):
//   overlap d = a^2/R* - 2 sqrt(pi gamma a / E*)                 (1)
//   F_el    = 4 E* a^3 / (3 R*) - 4 sqrt(pi gamma E*) a^(3/2)     (2)
// The least force along (1)-(2) is -F_c, F_c = 3 pi gamma R* (the pull-off
// force under force control), at a negative overlap; the contact forms at
// d = 0 and breaks at the least overlap (1) allows, jkr_break_overlap().

// Contact radius a of overlap d on the stable branch of (1): with x =
// sqrt(a), f(x) = x^4/R* - c x - d, c = 2 sqrt(pi gamma/E*), is convex and
// increasing there, so Newton's method from a point above the root, x0 =
// (R* max(d,0))^(1/4) + (c R*)^(1/3) (f(x0) >= 0 by expanding x0^4),
// descends to it monotonically; 60 steps bound it (it takes about 8).
WINNOW_HD_INLINE double jkr_contact_radius(double overlap, double r_eff, double jkr_length) {
  const double c = 2.0 * jkr_length;
  double x = sqrt(sqrt(r_eff * (overlap > 0.0 ? overlap : 0.0))) + cbrt(c * r_eff);
  for (int it = 0; it < 60; ++it) {
    const double x3 = x * x * x;
    const double step = (x3 * x / r_eff - c * x - overlap) / (4.0 * x3 / r_eff - c);
    x -= step;
    if (!(fabs(step) > 1e-15 * x)) break;
  }
  return x * x;
}

// Where a JKR contact breaks: the contact radius at the least overlap (1)
// allows (dd/da = 0), a_b = (pi gamma R*^2 / (4 E*))^(1/3), and that
// overlap d_b, (1) at a_b (negative).
WINNOW_HD_INLINE double jkr_break_radius(double r_eff, double jkr_length) {
  return cbrt(0.25 * jkr_length * jkr_length * r_eff * r_eff);
}
WINNOW_HD_INLINE double jkr_break_overlap(double r_eff, double jkr_length) {
  const double a = jkr_break_radius(r_eff, jkr_length);
  return a * a / r_eff - 2.0 * jkr_length * sqrt(a);
}

// JKR's normal law. The dashpots and the tangential spring are
// Hertz-Mindlin's with the contact radius a in place of sqrt(R* d) (at
// gamma = 0 they are Hertz-Mindlin's); the Coulomb limit is mu |F_n + 2
// F_c| (Thornton & Yin 1991), so a cohesive contact at rest still has
// friction. The force is not clipped: attraction is the model.
WINNOW_HD_INLINE NormalLaw jkr_law(const ContactGeometry& g, const PairProperties& p) {
  const double a = jkr_contact_radius(g.overlap, g.r_eff, p.jkr_length);
  const double a32 = a * sqrt(a);
  const double elastic = 4.0 * p.e_star * a * a * a / (3.0 * g.r_eff) -
                         4.0 * p.jkr_length * p.e_star * a32;  // 4 sqrt(pi gamma E*) = 4 jkr_length E*
  const double root = sqrt(g.m_eff * a);
  const double pi = 3.14159265358979323846;
  return {elastic, (4.0 / 3.0) * p.e_star * a, 8.0 * p.g_star * a, p.normal_damping_factor * root,
          p.tangential_damping_factor * root, 6.0 * pi * p.surface_energy * g.r_eff, false};
}

// Forces of one contact of the pair (PairProperties' sub-models); updates
// the history springs. `overlap` > 0, or for a JKR pair held since it
// touched, above jkr_break_overlap(). U: the run's uniform law, if any
// (then no choice is made here; docs/performance.md measures what choosing
// per contact costs).
template <UniformLaw U = UniformLaw::any>
WINNOW_HD_INLINE ContactForce contact_force(const ContactGeometry& g, const PairProperties& p,
                                            const ContactSettings& s, double dt, ContactHistory& h) {
  NormalLaw law;
  if constexpr (U != UniformLaw::any) {
    law = hertz_law(g, p, s);
  } else if (p.cohesion == CohesionModel::jkr) {
    law = jkr_law(g, p);
  } else if (p.normal_model == NormalModel::linear) {
    law = linear_law(g, p, s);
  } else {
    law = hertz_law(g, p, s);
  }
  constexpr int kRolling = U == UniformLaw::any ? -1 : int(U);
  return spring_dashpot_contact<kRolling>(g, p, s, dt, h, law);
}

// The law all n_pairs pairs of a table share, or `any`.
inline UniformLaw uniform_law_of(const PairProperties* pairs, std::size_t n_pairs) {
  if (n_pairs == 0) return UniformLaw::any;
  const RollingModel rolling = pairs[0].rolling_model;
  for (std::size_t k = 0; k < n_pairs; ++k) {
    const PairProperties& p = pairs[k];
    if (p.normal_model != NormalModel::hertz || p.cohesion != CohesionModel::none ||
        p.tangential_model != TangentialModel::mindlin || p.rolling_model != rolling)
      return UniformLaw::any;
  }
  return UniformLaw(int(rolling));
}

// How far apart (a gap > 0) a contact that touched may be and still hold:
// JKR's |d_b|, 0 for pairs without cohesion.
WINNOW_HD_INLINE double contact_reach(const PairProperties& p, double r_eff) {
  return p.cohesion == CohesionModel::jkr ? -jkr_break_overlap(r_eff, p.jkr_length) : 0.0;
}

// Elastic energy stored in a Hertz contact: (8/15) E* sqrt(R*) d^(5/2).
WINNOW_HD_INLINE double hertz_elastic_energy(double e_star, double r_eff, double overlap) {
  return (8.0 / 15.0) * e_star * sqrt(r_eff) * overlap * overlap * sqrt(overlap);
}

// JKR's potential along (1), U(a) = 8 E* a^5 / (15 R*^2) - (8/3) sqrt(pi
// gamma E*) a^(7/2) / R* + 2 pi gamma a^2, whose slope dU/da is F_el dd/da.
WINNOW_HD_INLINE double jkr_potential(const PairProperties& p, double r_eff, double a) {
  const double pi = 3.14159265358979323846;
  const double k = p.jkr_length * p.e_star;  // sqrt(pi gamma E*)
  return 8.0 * p.e_star * a * a * a * a * a / (15.0 * r_eff * r_eff) - (8.0 / 3.0) * k * a * a * a * sqrt(a) / r_eff +
         2.0 * pi * p.surface_energy * a * a;
}

// The energy of a JKR contact: the integral of (2) along (1) from the
// breaking point, U(a) - U(a_b). Negative in the adhesive well; 0 where the
// contact breaks.
WINNOW_HD_INLINE double jkr_elastic_energy(const PairProperties& p, double r_eff, double overlap) {
  const double a = jkr_contact_radius(overlap, r_eff, p.jkr_length);
  return jkr_potential(p, r_eff, a) - jkr_potential(p, r_eff, jkr_break_radius(r_eff, p.jkr_length));
}

// Elastic energy of a contact of the pair's law: Hertz's, k_n d^2 / 2, or JKR's potential.
WINNOW_HD_INLINE double contact_elastic_energy(const PairProperties& p, double r_eff, double overlap) {
  if (p.cohesion == CohesionModel::jkr) return jkr_elastic_energy(p, r_eff, overlap);
  if (p.normal_model == NormalModel::linear) return 0.5 * p.normal_stiffness * overlap * overlap;
  return hertz_elastic_energy(p.e_star, r_eff, overlap);
}

}  // namespace winnow
