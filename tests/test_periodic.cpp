// Periodic boundaries: contacts found and kept across the faces.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "dem_test_support.hpp"
#include "dem/time_step.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double r = 2e-3, period = 0.03;

// Three frictional spheres stacked as a pyramid (two on a frictionless floor,
// one resting in their groove, all in the x-z plane) sliding along x at 1 m/s. In a periodic box
// the pyramid crosses the x faces; `shift` moves the non-periodic reference.
Scene pyramid(bool periodic, double shift) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.3, 0.5));
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.3, 0.5));
  PairOverride slippery;
  slippery.material_a = 0;
  slippery.material_b = 1;
  slippery.friction = 0.0;
  s.overrides.push_back(slippery);
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
  s.settings.gravity = {0, 0, -9.81};
  const double x0 = period - 3e-3 + shift;
  const double h = std::sqrt(3.0) * r * 0.999;  // top sphere slightly into the groove
  s.add_sphere({x0 - r, 0, r}, {1, 0, 0}, r);
  s.add_sphere({x0 + r, 0, r}, {1, 0, 0}, r);
  s.add_sphere({x0, 0, r + h}, {1, 0, 0}, r);
  if (periodic) {
    s.settings.periodic.periodic[0] = true;
    s.settings.periodic.lo = {0, -1, -1};
    s.settings.periodic.hi = {period, 1, 1};
  }
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
  s.settings.skin = 1e-3;
  return s;
}

}  // namespace

// The periodic pyramid crosses the x faces while its top sphere is held by
// friction; relative positions, velocities and the contact springs agree
// with the same pyramid moving in open space to 1e-9 (round-off of the
// coordinates, which differ by the shift), and both contacts persist.
TEST(Periodic, ContactsCrossTheFacesWithTheirSprings) {
  Scene a = pyramid(true, 0.0), b = pyramid(false, 1.0);
  DemSystem wrapped = a.make(), open = b.make();
  const long steps = long(0.02 / wrapped.time_step());  // travels 20 mm: crosses x = 30 mm
  bool crossed = false;
  for (long k = 0; k < steps; ++k) {
    wrapped.step();
    open.step();
    const HostParticles p = wrapped.particles_by_id();
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) crossed = crossed || (p.pos[i].x < 0.01 && p.pos[j].x > 0.02);
    ASSERT_EQ(wrapped.diagnostics().particle_contacts, 2) << "step " << k;
  }
  EXPECT_TRUE(crossed) << "the pyramid should have straddled the periodic faces";
  const HostParticles p = wrapped.particles_by_id(), q = open.particles_by_id();
  const PeriodicBox& box = a.settings.periodic;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(p.pos[i].x, 0.0);
    EXPECT_LT(p.pos[i].x, period);
    const Vec3 dp = box.minimum_image(p.pos[i] - p.pos[0]), dq = q.pos[i] - q.pos[0];
    EXPECT_LT(norm(dp - dq), 1e-9);
    EXPECT_LT(norm(p.vel[i] - q.vel[i]), 1e-9);
    EXPECT_LT(norm(p.omega[i] - q.omega[i]), 1e-6);
  }
  // The springs of the two sphere-sphere contacts, by ids.
  auto springs = [](DemSystem& sys) {
    const HostParticles s = sys.particles().download();
    const std::vector<int> rows = sys.neighbors().row_start.to_host(), part = sys.neighbors().partner.to_host();
    const std::vector<Vec3> shear = sys.neighbors().shear.to_host();
    double sum = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int k = rows[i]; k < rows[i + 1]; ++k) sum += norm(shear[std::size_t(k)]);
    return sum;
  };
  const double sp = springs(wrapped), sq = springs(open);
  EXPECT_GT(sq, 0.0);
  EXPECT_NEAR(sp, sq, 1e-6 * sq);
}

// A fully periodic gas: nothing escapes the box, linear momentum is kept to
// round-off, and collisions across the faces happen.
TEST(Periodic, GasInAFullyPeriodicBox) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2700.0, 0.5, 0.3));
  for (int d = 0; d < 3; ++d) s.settings.periodic.periodic[d] = true;
  s.settings.periodic.lo = {0, 0, 0};
  s.settings.periodic.hi = {0.02, 0.02, 0.02};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        s.add_sphere({0.005 * i + 0.0025, 0.005 * j + 0.0025, 0.005 * k + 0.0025}, {u(rng), u(rng), u(rng)}, r);
  s.settings.time_step = 0.2 * rayleigh_time(s.materials[0], r);
  DemSystem sys = s.make();
  const Momentum before = momentum(sys.particles_by_id());
  long across = 0;
  for (int k = 0; k < 4000; ++k) {
    sys.step();
    if (k % 20) continue;
    const HostParticles p = sys.particles().download();
    const std::vector<int> rows = sys.neighbors().row_start.to_host(), part = sys.neighbors().partner.to_host();
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int q = rows[i]; q < rows[i + 1]; ++q) {
        const Vec3 d = p.pos[i] - p.pos[std::size_t(part[std::size_t(q)])];
        if (norm(d) > 0.01 && norm(s.settings.periodic.minimum_image(d)) < 2 * r) ++across;
      }
  }
  const HostParticles p = sys.particles_by_id();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (double c : {p.pos[i].x, p.pos[i].y, p.pos[i].z}) {
      EXPECT_GE(c, 0.0);
      EXPECT_LT(c, 0.02);
    }
  }
  EXPECT_GT(across, 0);
  EXPECT_LT(norm(momentum(p).total - before.total), 1e-12 * before.scale);
}

TEST(Periodic, TooShortAPeriodIsRefused) {
  Scene s = pyramid(true, 0.0);
  s.settings.periodic.hi.x = 0.012;  // < 3 x (4 mm + 1 mm)
  s.particles.pos = {{0.001, -r, r}, {0.001, r, r}, {0.001, 0, 0.006}};
  EXPECT_THROW(s.make(), std::invalid_argument);
}
