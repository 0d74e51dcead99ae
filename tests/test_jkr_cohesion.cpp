// JKR cohesion ([[pair]] cohesion = "jkr"; docs/dem-physics.md, "JKR
// cohesion") against JKR theory (Johnson, Kendall & Roberts 1971): with
// surface energy gamma per surface the least force along the JKR curve is
// -F_c, F_c = 3 pi gamma R*, and a contact pulled apart by a slowly growing
// force lets go when that force reaches F_c (the pull-off force under force
// control), at a negative overlap, and breaks at d_b = the least overlap
// the curve allows.
//
// Set-up: spheres of 1 mm (E 1e7 Pa, nu 0.3, 2500 kg/m^3, e = 1: no
// dashpot, so the force is the elastic JKR force alone), gamma 0.05 J/m^2,
// no gravity; a pair (R* = 0.5 mm, F_c = 2.36e-4 N) and a sphere on a plane
// (R* = R, the plane's modulus 1e40). They start at rest at the overlap
// where the JKR force is zero, and a pulling force (on each sphere of the
// pair, opposite ways) grows at F_c / 0.2 s to 0.9 F_c, then ten times more
// slowly, F_c / 2 s, until the contact breaks.
//
// Tolerances. The force at which the contact lets go exceeds F_c by the
// ramp's growth while the spheres leave the curve's minimum (where the
// force is flat, so they leave it slowly) and run to the breaking point:
// rate x tau, with the delay tau of leaving a saddle-node growing as
// rate^(-1/3), so the excess as rate^(2/3). At a single rate of F_c / 0.4 s
// it measured +0.49 % (pair) and +0.45 % (wall); with the final ramp five
// times slower +0.24 % and +0.23 %: to 0.5 % (the issue asks 1 %), and
// never below F_c (1e-3). The least contact force seen along the pull is the law's minimum
// sampled at the positions the steps reach, F(d_k) - F_min ~ F'' (v dt)^2
// / 2 near the flat minimum (measured 6e-9 of F_c): to 1e-6.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "dem/contact_law.hpp"
#include "dem/material.hpp"
#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double kRadius = 1e-3, kGamma = 0.05, kDt = 4e-6, kRampTime = 0.4;

Material bead() { return material(1e7, 0.3, 2500.0, 1.0, 0.3); }

PairOverride jkr(int a, int b, double gamma = kGamma) {
  PairOverride o;
  o.material_a = a;
  o.material_b = b;
  o.surface_energy = gamma;
  return o;
}

// The overlap where the JKR force is zero: a^(3/2) = 3 L R* in (2), L =
// sqrt(pi gamma / E*); d = sqrt(a) L from (1).
double rest_overlap(const PairProperties& p, double r_eff) {
  const double a = std::cbrt(std::pow(3.0 * p.jkr_length * r_eff, 2.0));
  return std::sqrt(a) * p.jkr_length;
}

struct PullOff {
  double force_at_break = 0.0;  // the pulling force when the contact broke
  double least_contact_force = 0.0;  // most negative (tensile) contact force, along the pull
  double gap_at_break = 0.0;  // gap (-overlap) at the first step apart
  long steps = 0;
};

// Pulls sphere 1 away from sphere 0 (the pair, two_spheres) or sphere 0
// from the plane z = 0 with the growing force above, until the contact breaks;
// `rebuild_every` > 0 rebuilds the neighbour list before every such step.
PullOff pull_apart(bool two_spheres, int rebuild_every = 0) {
  Scene s;
  s.materials = {bead(), rigid_like(bead())};
  s.overrides = {jkr(0, 0), jkr(0, 1)};
  s.settings.time_step = kDt;
  s.settings.skin = 0.1 * kRadius;
  const std::vector<PairProperties> table = pair_table(s.materials, s.overrides);
  const PairProperties& p = table[two_spheres ? 0 : 1];
  const double r_eff = two_spheres ? 0.5 * kRadius : kRadius;
  const double d0 = rest_overlap(p, r_eff);
  const double f_c = 3.0 * pi * kGamma * r_eff;
  const double fast = f_c / (0.5 * kRampTime), slow = 0.2 * fast, t_switch = 0.9 * f_c / fast;
  const Vec3 axis{0, 0, 1};
  int pulled = 0;  // id of the pulled sphere
  if (two_spheres) {
    s.add_sphere({0, 0, -(kRadius - 0.5 * d0)}, {}, kRadius);
    s.add_sphere({0, 0, kRadius - 0.5 * d0}, {}, kRadius);
    pulled = 1;
  } else {
    s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
    s.add_sphere({0, 0, kRadius - d0}, {}, kRadius);
  }
  DemSystem sys = s.make();
  double applied = 0.0;
  long calls = 0;
  sys.set_force_hook([&] {
    const double t = double(++calls) * kDt;
    applied = t < t_switch ? fast * t : fast * t_switch + slow * (t - t_switch);
    const std::vector<std::int64_t> ids = sys.particles().id.to_host();
    std::vector<Vec3> f(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == pulled) f[i] = applied * axis;
      else if (two_spheres) f[i] = -applied * axis;
    }
    sys.particles().ext_force.assign(f);
  });
  PullOff out;
  const long max_steps = long(4.0 * kRampTime / kDt);
  for (long k = 0; k < max_steps; ++k) {
    if (rebuild_every > 0 && k % rebuild_every == 0) sys.rebuild_neighbor_list();
    sys.step();
    const HostParticles h = sys.particles_by_id();
    const double gap = two_spheres ? norm(h.pos[1] - h.pos[0]) - 2.0 * kRadius : h.pos[0].z - kRadius;
    const double contact = dot(h.force[std::size_t(pulled)], axis) - applied;  // the total less the pull
    out.least_contact_force = std::fmin(out.least_contact_force, contact);
    if (gap > contact_reach(p, r_eff)) {
      out.force_at_break = applied;
      out.gap_at_break = gap;
      out.steps = k + 1;
      EXPECT_EQ(contact, 0.0) << "a broken contact pulls";
      return out;
    }
  }
  ADD_FAILURE() << "the contact did not break within " << max_steps << " steps";
  return out;
}

void expect_pull_off(bool two_spheres) {
  const double r_eff = two_spheres ? 0.5 * kRadius : kRadius;
  const double f_c = 3.0 * pi * kGamma * r_eff;
  const PullOff r = pull_apart(two_spheres);
  std::printf("  %s: F_c = 3 pi gamma R* = %.6e N; pulled off at %.6e N (%+.2e), least contact force %.6e N "
              "(%+.2e), broke at a gap of %.3e m after %ld steps\n",
              two_spheres ? "pair" : "wall", f_c, r.force_at_break, r.force_at_break / f_c - 1.0,
              r.least_contact_force, -r.least_contact_force / f_c - 1.0, r.gap_at_break, r.steps);
  EXPECT_NEAR(r.force_at_break, f_c, 0.005 * f_c);
  EXPECT_GE(r.force_at_break, f_c * (1.0 - 1e-3)) << "let go before the curve's minimum";
  EXPECT_NEAR(-r.least_contact_force, f_c, 1e-6 * f_c);
}

}  // namespace

// The law itself: the contact radius solves (1), the force's least value
// along the curve is -3 pi gamma R* and lies at a negative overlap, the
// potential's slope is the force, and at gamma -> 0 the force is Hertz's.
TEST(JkrCohesion, LawHasTheJkrPullOffForceAndPotential) {
  const Material m = bead();
  const PairProperties p = combine(m, m, {jkr(0, 0)}, 0, 0);
  const double r_eff = 0.5 * kRadius, l = p.jkr_length;
  const double f_c = 3.0 * pi * kGamma * r_eff;
  const double d_b = jkr_break_overlap(r_eff, l);
  ASSERT_LT(d_b, 0.0);
  double least = 0.0, at = 0.0;
  const int n = 200000;
  const double d_hi = 4.0 * rest_overlap(p, r_eff);
  for (int k = 0; k <= n; ++k) {
    const double d = d_b + (d_hi - d_b) * k / n;
    const double a = jkr_contact_radius(d, r_eff, l);
    EXPECT_NEAR(a * a / r_eff - 2.0 * l * std::sqrt(a), d, 1e-12 * std::fabs(d_hi)) << d;  // (1)
    const double f = 4.0 * p.e_star * a * a * a / (3.0 * r_eff) - 4.0 * std::sqrt(pi * kGamma * p.e_star) * a * std::sqrt(a);
    if (f < least) {
      least = f;
      at = d;
    }
    if (k % 20000 == 7) {  // the potential's slope, by central differences of 1e-4 of the range
      const double h = 1e-4 * (d_hi - d_b);
      if (d - h > d_b && d + h < d_hi) {
        const double slope = (jkr_elastic_energy(p, r_eff, d + h) - jkr_elastic_energy(p, r_eff, d - h)) / (2.0 * h);
        EXPECT_NEAR(slope, f, 1e-5 * f_c) << d;
      }
    }
  }
  std::printf("  least force %.9e N at overlap %.4e m (F_c %.9e N; breaks at %.4e m)\n", least, at, f_c, d_b);
  // The scan's spacing puts the sampled minimum within (spacing)^2 of it.
  EXPECT_NEAR(-least, f_c, 1e-8 * f_c);
  EXPECT_LT(at, 0.0);
  EXPECT_GT(at, d_b);
  EXPECT_NEAR(jkr_elastic_energy(p, r_eff, d_b), 0.0, 1e-12 * f_c * std::fabs(d_b));
  // gamma -> 0: Hertz. At 1e-12 J/m^2 the adhesive term is 1e-6 of the elastic one here.
  const PairProperties faint = combine(m, m, {jkr(0, 0, 1e-12)}, 0, 0);
  const double d = 1e-5;
  const double hertz = 4.0 / 3.0 * p.e_star * std::sqrt(r_eff) * std::pow(d, 1.5);
  const double a = jkr_contact_radius(d, r_eff, faint.jkr_length);
  const double f = 4.0 * p.e_star * a * a * a / (3.0 * r_eff) - 4.0 * faint.jkr_length * p.e_star * a * std::sqrt(a);
  EXPECT_NEAR(f, hertz, 1e-5 * hertz);
}

TEST(JkrCohesion, PairPullsOffAtThreePiGammaRStar) { expect_pull_off(true); }

TEST(JkrCohesion, WallPullsOffAtThreePiGammaR) { expect_pull_off(false); }

// A held contact at a gap (the last part of the pull) survives neighbour-list
// rebuilds: the touching flags move with the springs. Rebuilding before
// every seventh step (some 40 rebuilds while it holds at a gap) changes
// nothing.
TEST(JkrCohesion, HeldContactSurvivesListRebuilds) {
  const PullOff plain = pull_apart(true);
  const PullOff rebuilt = pull_apart(true, 7);
  EXPECT_EQ(rebuilt.steps, plain.steps);
  EXPECT_EQ(rebuilt.force_at_break, plain.force_at_break);
  EXPECT_EQ(rebuilt.least_contact_force, plain.least_contact_force);
}

// Spheres that have not touched feel nothing at a gap inside the breaking
// gap, before and after a rebuild (JKR contacts form at zero overlap); the
// same two spheres once touched, and then held at that gap, attract.
TEST(JkrCohesion, NoAttractionBeforeFirstTouch) {
  Scene s;
  s.materials = {bead()};
  s.overrides = {jkr(0, 0)};
  s.settings.time_step = kDt;
  const PairProperties p = pair_table(s.materials, s.overrides)[0];
  const double r_eff = 0.5 * kRadius, gap = 0.5 * contact_reach(p, r_eff);
  s.add_sphere({0, 0, 0}, {}, kRadius);
  s.add_sphere({0, 0, 2.0 * kRadius + gap}, {}, kRadius);
  DemSystem sys = s.make();
  EXPECT_EQ(norm(sys.particles_by_id().force[1]), 0.0);
  sys.rebuild_neighbor_list();
  sys.recompute_forces();
  EXPECT_EQ(norm(sys.particles_by_id().force[1]), 0.0);
  sys.step();
  EXPECT_EQ(norm(sys.particles_by_id().force[1]), 0.0);
}

// The tangential sub-model "none": a sphere sliding on a plane under its
// weight with mu = 0.5 keeps its speed and gains no spin; with Mindlin it
// slows at mu g until it rolls (5/7 of the speed, Coulomb's law).
TEST(ContactSubModels, TangentialNoneHasNoFriction) {
  for (const bool none : {false, true}) {
    Scene s;
    s.materials = {material(1e7, 0.3, 2500.0, 0.5, 0.5), rigid_like(material(1e7, 0.3, 2500.0, 0.5, 0.5))};
    PairOverride o;
    o.material_a = 0;
    o.material_b = 1;
    if (none) o.tangential = TangentialModel::none;
    s.overrides = {o};
    s.settings.gravity = {0, 0, -9.81};
    s.settings.time_step = 1e-5;
    s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
    const double v0 = 0.5;
    s.add_sphere({0, 0, kRadius - 1.2e-6}, {v0, 0, 0}, kRadius);
    DemSystem sys = s.make();
    sys.run(5000);  // 0.05 s: sliding stops after 2 v0 / (7 mu g) = 0.029 s with friction
    const HostParticles h = sys.particles_by_id();
    std::printf("  tangential %s: vx %.6f m/s, spin %.4f rad/s\n", none ? "none" : "mindlin", h.vel[0].x,
                h.omega[0].y);
    if (none) {
      EXPECT_NEAR(h.vel[0].x, v0, 1e-9);
      EXPECT_EQ(norm(h.omega[0]), 0.0);
    } else {
      EXPECT_NEAR(h.vel[0].x, 5.0 / 7.0 * v0, 0.01 * v0);  // the rolling speed; the sliding-to-rolling test checks it closely
    }
  }
}

// A [[pair]]'s rolling model applies to that pair only: on a plane of
// constant-torque rolling resistance, with the case's default none, a
// rolling sphere stops where the case-wide constant-torque model stops it,
// step for step; a sphere on a plane of the default model keeps rolling.
TEST(ContactSubModels, RollingModelPerPairIsTheCaseWideOneForThatPair) {
  auto roll = [](RollingModel case_wide, std::optional<RollingModel> on_plane) {
    Scene s;
    const Material m = material(1e7, 0.3, 2500.0, 0.5, 0.5, 0.1);
    s.materials = {m, rigid_like(m)};
    PairOverride o;
    o.material_a = 0;
    o.material_b = 1;
    o.rolling = on_plane;
    s.overrides = {o};
    s.settings.contact.rolling = case_wide;
    s.settings.gravity = {0, 0, -9.81};
    s.settings.time_step = 1e-5;
    s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
    const double v0 = 0.1;
    s.add_sphere({0, 0, kRadius - 1.2e-6}, {v0, 0, 0}, kRadius, 0, {0, v0 / kRadius, 0});
    DemSystem sys = s.make();
    sys.run(20000);
    return sys.particles_by_id();
  };
  const HostParticles wide = roll(RollingModel::constant_torque, std::nullopt);
  const HostParticles per_pair = roll(RollingModel::none, RollingModel::constant_torque);
  const HostParticles free = roll(RollingModel::none, std::nullopt);
  std::printf("  x after 0.2 s: case-wide CDT %.6e m, CDT on the plane's pair %.6e m, none %.6e m\n",
              wide.pos[0].x, per_pair.pos[0].x, free.pos[0].x);
  EXPECT_EQ(per_pair.pos[0].x, wide.pos[0].x);
  EXPECT_EQ(per_pair.vel[0].x, wide.vel[0].x);
  EXPECT_LT(std::fabs(wide.vel[0].x), 1e-3 * 0.1);  // stopped (it stops after v0 / (5/7 mu_r g) = 0.14 s)
  EXPECT_GT(free.vel[0].x, 0.99 * 0.1);
}

// The table: the case's rolling model unless a [[pair]] names one; rolling
// springs kept when any pair is elastic-plastic.
TEST(ContactSubModels, PairTableResolvesEachPairsModels) {
  const Material m = bead();
  PairOverride o;
  o.material_a = 0;
  o.material_b = 1;
  o.rolling = RollingModel::none;
  o.tangential = TangentialModel::none;
  o.surface_energy = 0.1;
  const std::vector<PairProperties> t = pair_table({m, m}, {o}, RollingModel::elastic_plastic);
  EXPECT_EQ(t[0].rolling_model, RollingModel::elastic_plastic);
  EXPECT_EQ(t[0].tangential_model, TangentialModel::mindlin);
  EXPECT_EQ(t[0].cohesion, CohesionModel::none);
  for (int k : {1, 2}) {
    EXPECT_EQ(t[std::size_t(k)].rolling_model, RollingModel::none);
    EXPECT_EQ(t[std::size_t(k)].tangential_model, TangentialModel::none);
    EXPECT_EQ(t[std::size_t(k)].cohesion, CohesionModel::jkr);
    EXPECT_DOUBLE_EQ(t[std::size_t(k)].jkr_length, std::sqrt(pi * 0.1 / t[std::size_t(k)].e_star));
  }
  EXPECT_TRUE(uses_rolling_springs({o}, RollingModel::elastic_plastic));
  EXPECT_FALSE(uses_rolling_springs({o}, RollingModel::constant_torque));
  o.rolling = RollingModel::elastic_plastic;
  EXPECT_TRUE(uses_rolling_springs({o}, RollingModel::none));
}

// Programs that build a system without a case file get the same refusals:
// JKR on a linear pair, with a triangle mesh of either material, or with a
// breaking gap beyond the skin.
TEST(JkrCohesion, SystemRefusesWhatItCannotHold) {
  auto make = [](auto&& change) {
    Scene s;
    s.materials = {bead(), bead()};
    s.overrides = {jkr(0, 1)};
    s.settings.time_step = kDt;
    s.add_sphere({0, 0, 0}, {}, kRadius);
    change(s);
    try {
      s.make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(make([](Scene&) {}), "");
  EXPECT_NE(make([](Scene& s) { s.overrides[0].linear_stiffness = 1e3; }).find("needs the Hertz normal law"),
            std::string::npos);
  const std::string mesh = make([](Scene& s) {
    TriangleMesh m;
    m.name = "plate";
    m.vertices = {{0, 0, -0.01}, {0.01, 0, -0.01}, {0, 0.01, -0.01}};
    m.material = 1;
    s.settings.meshes.push_back(m);
  });
  EXPECT_NE(mesh.find("mesh \"plate\": JKR cohesion with triangle meshes is not supported"), std::string::npos)
      << mesh;
  const std::string skin = make([](Scene& s) {
    s.overrides[0].surface_energy = 1e5;
    s.settings.skin = 1e-5;
  });
  EXPECT_NE(skin.find("not less than the neighbour skin"), std::string::npos) << skin;
}

// The run's uniform law (contact_law.hpp, UniformLaw): found when every pair
// shares Hertz-Mindlin, Mindlin tangential, no cohesion and one rolling
// model; the kernels compiled for it give the same bits as the general
// ones, which a pair of another law elsewhere in the table selects.
TEST(ContactSubModels, UniformLawKernelsAreTheGeneralOnesForThatLaw) {
  const Material m = material(1e7, 0.3, 2700.0, 0.6, 0.5, 0.05);
  for (RollingModel rolling : {RollingModel::none, RollingModel::constant_torque, RollingModel::elastic_plastic}) {
    const std::vector<PairProperties> t = pair_table({m, m}, {}, rolling);
    EXPECT_EQ(int(uniform_law_of(t.data(), t.size())), int(rolling));
  }
  PairOverride linear;
  linear.material_a = linear.material_b = 1;
  linear.linear_stiffness = 1e3;
  const std::vector<PairProperties> mixed = pair_table({m, m}, {linear});
  EXPECT_EQ(uniform_law_of(mixed.data(), mixed.size()), UniformLaw::any);
  PairOverride cdt;
  cdt.material_a = 0;
  cdt.material_b = 1;
  cdt.rolling = RollingModel::constant_torque;
  const std::vector<PairProperties> two_rolling = pair_table({m, m}, {cdt});
  EXPECT_EQ(uniform_law_of(two_rolling.data(), two_rolling.size()), UniformLaw::any);

  auto run = [&](RollingModel rolling, bool general) {
    Scene s;
    s.materials = {m, m};  // the second, unused by the spheres, makes the table mixed when general
    if (general) s.overrides = {linear};
    s.settings.contact.rolling = rolling;
    s.settings.gravity = {0, 0, -9.81};
    s.settings.time_step = 2e-6;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k)
          s.add_sphere({4.4e-3 * (i + 0.5), 4.4e-3 * (j + 0.5), 4.4e-3 * (k + 0.5)}, {u(rng), u(rng), u(rng)}, 2e-3);
    for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
      s.walls.push_back(plane({0, 0, 0}, n, 0));
      s.walls.push_back(plane({0.022, 0.022, 0.2}, n, 0));
    }
    DemSystem sys = s.make();
    sys.run(10000);  // 20 ms: the spheres meet each other and the walls
    EXPECT_GT(sys.diagnostics().particle_contacts, 10);
    return sys.particles_by_id();
  };
  for (RollingModel rolling : {RollingModel::none, RollingModel::constant_torque, RollingModel::elastic_plastic}) {
    EXPECT_TRUE(same_particle_bits(run(rolling, false), run(rolling, true))) << "rolling model " << int(rolling);
  }
}
