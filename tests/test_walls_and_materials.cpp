// Wall geometry, material combination and the external-force hook.
#include <gtest/gtest.h>

#include "dem/unstable_state.hpp"
#include "dem_test_support.hpp"
#include "dem/time_step.hpp"

using namespace winnow;
using namespace winnow::test;

TEST(Walls, PlaneIsTwoSided) {
  const Wall w = plane({0, 0, 1}, {0, 0, 1}, 0);
  Vec3 n;
  double overlap;
  ASSERT_TRUE(wall_contact(w, {5, -3, 1.4}, 0.5, n, overlap));
  EXPECT_NEAR(overlap, 0.1, 1e-12);
  EXPECT_EQ(n.z, 1.0);
  ASSERT_TRUE(wall_contact(w, {0, 0, 0.7}, 0.5, n, overlap));
  EXPECT_NEAR(overlap, 0.2, 1e-12);
  EXPECT_EQ(n.z, -1.0);
  EXPECT_FALSE(wall_contact(w, {0, 0, 1.5}, 0.5, n, overlap));
}

TEST(Walls, RectangleFaceEdgeAndCorner) {
  const Wall w = rectangle_z({0, 0, 0}, 1.0, 0.5, 0);
  Vec3 n;
  double overlap;
  ASSERT_TRUE(wall_contact(w, {0.3, 0.2, 0.4}, 0.5, n, overlap));  // face
  EXPECT_NEAR(overlap, 0.1, 1e-12);
  EXPECT_NEAR(n.z, 1.0, 1e-12);
  ASSERT_TRUE(wall_contact(w, {1.3, 0.0, 0.3}, 0.5, n, overlap));  // edge x = 1
  EXPECT_NEAR(overlap, 0.5 - std::sqrt(0.09 + 0.09), 1e-12);
  EXPECT_NEAR(n.x, n.z, 1e-12);
  ASSERT_TRUE(wall_contact(w, {1.2, 0.7, 0.2}, 0.5, n, overlap));  // corner (1, 0.5, 0)
  EXPECT_NEAR(overlap, 0.5 - std::sqrt(0.12), 1e-12);
  EXPECT_FALSE(wall_contact(w, {1.6, 0.0, 0.0}, 0.5, n, overlap));  // beside it
}

TEST(Walls, SolidBoxFaceEdgeAndInside) {
  Wall w;
  w.kind = WallKind::box_obstacle;
  w.lo = {0, 0, 0};
  w.hi = {1, 1, 1};
  Vec3 n;
  double overlap;
  ASSERT_TRUE(wall_contact(w, {0.5, 0.5, 1.3}, 0.5, n, overlap));
  EXPECT_NEAR(overlap, 0.2, 1e-12);
  EXPECT_NEAR(n.z, 1.0, 1e-12);
  ASSERT_TRUE(wall_contact(w, {-0.2, 0.5, -0.2}, 0.5, n, overlap));  // edge
  EXPECT_NEAR(n.x, -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(n.z, -std::sqrt(0.5), 1e-12);
  ASSERT_TRUE(wall_contact(w, {0.5, 0.9, 0.5}, 0.5, n, overlap));  // centre inside: out via y = 1
  EXPECT_NEAR(n.y, 1.0, 1e-12);
  EXPECT_NEAR(overlap, 0.6, 1e-12);
}

// A sphere dropped elastically onto the middle of a rectangle bounces back
// to its height; one dropped beside it falls past.
TEST(Walls, SphereBouncesOnRectangleAndMissesBesideIt) {
  Scene s;
  s.materials.push_back(material(1e8, 0.3, 2500.0, 1.0, 0.0));
  s.walls.push_back(rectangle_z({0, 0, 0}, 0.02, 0.02, 0));
  s.settings.gravity = {0, 0, -9.81};
  const double r = 2e-3;
  s.add_sphere({0, 0, 0.01}, {}, r);
  s.add_sphere({0.03, 0, 0.01}, {}, r);
  s.settings.time_step = 0.05 * rayleigh_time(s.materials[0], r);
  DemSystem sys = s.make();
  const double t_fall = std::sqrt(2.0 * (0.01 - r) / 9.81);
  sys.run(long(2.0 * t_fall / sys.time_step()));
  const HostParticles p = sys.particles_by_id();
  EXPECT_NEAR(p.pos[0].z, 0.01, 2e-4);  // back up (Verlet energy error of one bounce)
  EXPECT_LT(p.pos[1].z, -0.02);         // fell past the edge
}

TEST(Materials, HertzMindlinCombinationAndOverrides) {
  Material a = material(70e9, 0.3, 2700, 0.9, 0.3, 0.01), b = material(200e9, 0.25, 7800, 0.5, 0.5, 0.03);
  EXPECT_NEAR(effective_young_modulus(a, b), 1.0 / ((1 - 0.09) / 70e9 + (1 - 0.0625) / 200e9), 1.0);
  EXPECT_NEAR(effective_shear_modulus(a, b), 1.0 / (2 * 1.7 * 1.3 / 70e9 + 2 * 1.75 * 1.25 / 200e9), 1.0);
  EXPECT_NEAR(damping_ratio(0.5), std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + pi * pi), 1e-15);
  EXPECT_EQ(damping_ratio(1.0), 0.0);
  PairOverride o;
  o.material_a = 1;
  o.material_b = 0;
  o.friction = 0.8;
  const std::vector<PairProperties> t = pair_table({a, b}, {o});
  EXPECT_DOUBLE_EQ(t[1].restitution, 0.7);  // mean
  EXPECT_DOUBLE_EQ(t[1].rolling_friction, 0.02);
  EXPECT_DOUBLE_EQ(t[1].friction, 0.8);  // overridden, both orders
  EXPECT_DOUBLE_EQ(t[2].friction, 0.8);
  EXPECT_DOUBLE_EQ(t[0].friction, 0.3);
  EXPECT_DOUBLE_EQ(t[3].friction, 0.5);
}

// The external force/torque hook: a constant force F and torque T on a free
// sphere give x = F t^2 / (2m) and w = T t / I, exactly (Verlet integrates a
// constant force without error).
TEST(Integrator, ExternalForceAndTorqueHook) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 1000.0, 0.5, 0.3));
  s.add_sphere({0, 0, 0}, {}, 0.01);
  s.particles.ext_force = {{1e-3, 0, -2e-3}};
  s.particles.ext_torque = {{0, 0, 1e-6}};
  s.settings.time_step = 1e-4;
  DemSystem sys = s.make();
  sys.run(1000);
  const HostParticles p = sys.particles_by_id();
  const double m = p.mass[0], t = sys.time(), inertia = 0.4 * m * 1e-4;
  EXPECT_NEAR(p.pos[0].x, 1e-3 * t * t / (2 * m), 1e-12);
  EXPECT_NEAR(p.pos[0].z, -2e-3 * t * t / (2 * m), 1e-12);
  EXPECT_NEAR(p.omega[0].z, 1e-6 * t / inertia, 1e-12);
  EXPECT_NEAR(p.force[0].x, 1e-3, 1e-18);
}

// The external force and torque arrays are held only once written (48 B a
// sphere a DEM-only run does not need): a run without a hook holds neither,
// and held arrays stay one per particle through appends (zero for the new
// spheres, whichever side held them) and re-sorts.
TEST(Particles, ExternalForceArraysAreHeldOnlyOnceWritten) {
  HostParticles a, b;
  a.add({0, 0, 0}, {}, 0.01, 1000.0, 0, 0);
  a.add({1, 0, 0}, {}, 0.01, 1000.0, 0, 1);
  EXPECT_TRUE(a.ext_force.empty());
  b.add({2, 0, 0}, {}, 0.01, 1000.0, 0, 2);
  b.ext_force = {{1, 2, 3}};
  a.append(b);
  a.add({3, 0, 0}, {}, 0.01, 1000.0, 0, 3);
  ASSERT_EQ(a.ext_force.size(), 4u);
  EXPECT_TRUE(a.ext_torque.empty());
  for (std::size_t k : {0u, 1u, 3u}) EXPECT_EQ(norm(a.ext_force[k]), 0.0) << k;
  EXPECT_EQ(a.ext_force[2].z, 3.0);

  Particles p;
  HostParticles one;
  one.add({5, 0, 0}, {}, 0.01, 1000.0, 0, 9);
  p.upload(one);
  EXPECT_TRUE(p.ext_force.empty());
  EXPECT_EQ(p.view().ext_force, nullptr);
  p.append(b);  // held from here on, zero for the sphere before
  ASSERT_EQ(p.ext_force.size(), 2u);
  EXPECT_EQ(norm(p.ext_force.to_host()[0]), 0.0);
  EXPECT_EQ(p.ext_force.to_host()[1].y, 2.0);
  EXPECT_TRUE(p.ext_torque.empty());
  p.hold_external_torque();
  p.append(one);
  EXPECT_EQ(p.ext_torque.size(), 3u);
  p.permute(DeviceArray<int>(std::vector<int>{2, 1, 0}));
  EXPECT_EQ(p.ext_force.to_host()[1].y, 2.0);
  EXPECT_EQ(p.ext_force.size(), 3u);

  Scene s;
  s.materials.push_back(material(1e7, 0.3, 1000.0, 0.5, 0.3));
  for (int k = 0; k < 8; ++k) s.add_sphere({0.03 * k, 0, 0.01 * (k % 2)}, {0.1, 0, 0}, 0.01);
  s.settings.time_step = 1e-4;
  DemSystem sys = s.make();
  sys.run(200);
  sys.rebuild_neighbor_list();
  EXPECT_TRUE(sys.particles().ext_force.empty());
  EXPECT_TRUE(sys.particles().ext_torque.empty());
  EXPECT_TRUE(sys.particles_by_id().ext_force.empty());
}

// A state that turns non-finite stops the run at that step with a message
// instead of propagating NaN into the output.
TEST(Integrator, NonFiniteStateStopsWithAMessage) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 1000.0, 0.5, 0.3));
  s.add_sphere({0, 0, 0}, {}, 0.01);
  s.add_sphere({0.1, 0, 0}, {}, 0.01);
  s.particles.vel[1] = {NAN, 0, 0};
  s.settings.time_step = 1e-4;
  DemSystem sys = s.make();
  try {
    sys.step();
    FAIL() << "a NaN velocity went unnoticed";
  } catch (const UnstableStateError& e) {
    // The drivers add the likely cause (tests/test_instability_advice.cpp).
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unstable"), std::string::npos) << e.what();
  }
}

namespace {
Wall cylinder_x(double radius, bool inside, double length = 0.0) {
  Wall w;
  w.kind = WallKind::cylinder;
  w.point = {0, 0, 0};
  w.normal = {1, 0, 0};
  w.radius = radius;
  w.half_length = 0.5 * length;
  w.inside = inside;
  return w;
}
}  // namespace

TEST(Walls, CylinderInsideAndOutside) {
  Vec3 n;
  double overlap;
  const Wall tube = cylinder_x(1.0, true, 4.0);
  ASSERT_TRUE(wall_contact(tube, {1.5, 0.0, -0.8}, 0.25, n, overlap));
  EXPECT_NEAR(overlap, 0.05, 1e-12);
  EXPECT_NEAR(n.z, 1.0, 1e-12);  // towards the axis
  EXPECT_FALSE(wall_contact(tube, {0.0, 0.5, 0.0}, 0.25, n, overlap));
  EXPECT_FALSE(wall_contact(tube, {2.5, 0.0, -0.8}, 0.25, n, overlap));  // beyond the open end
  const Wall rod = cylinder_x(1.0, false);
  ASSERT_TRUE(wall_contact(rod, {100.0, 0.6, 0.8}, 0.25, n, overlap));
  EXPECT_NEAR(overlap, 0.25, 1e-12);
  EXPECT_NEAR(n.y, 0.6, 1e-12);
  EXPECT_NEAR(n.z, 0.8, 1e-12);
  EXPECT_FALSE(wall_contact(rod, {0.0, 0.0, 1.3}, 0.25, n, overlap));
}

// Inside a horizontal drum (R 50 mm) a damped sphere comes to rest at the
// bottom with the static Hertz overlap of a plane contact,
// d = (3 m g / (4 E* sqrt(r)))^(2/3), within 1%; an elastic sphere thrown
// radially across the drum comes back at the speed it left (1e-3).
TEST(Walls, SphereInCylinderRestsAtStaticOverlapAndBouncesElastically) {
  const double big_r = 0.05, r = 0.004, g = 9.81;
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.3, 0.3));
  Wall w = cylinder_x(big_r, true);
  s.walls.push_back(w);
  s.settings.gravity = {0, 0, -g};
  s.add_sphere({0, 0, -0.03}, {}, r);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
  DemSystem sys = s.make();
  sys.run(long(1.0 / sys.time_step()));
  const HostParticles p = sys.particles_by_id();
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const double overlap = std::pow(3.0 * p.mass[0] * g / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
  EXPECT_NEAR(-p.pos[0].z, big_r - r + overlap, 0.01 * overlap);
  EXPECT_NEAR(p.pos[0].y, 0.0, 1e-9);

  Scene e;
  e.materials.push_back(material(1e7, 0.3, 2500.0, 1.0, 0.0));
  e.walls.push_back(w);
  e.add_sphere({0, 0, 0}, {0, 0.6, 0.8}, r);
  e.settings.time_step = 0.02 * rayleigh_time(e.materials[0], r);
  DemSystem bounce = e.make();
  bounce.run(long((big_r - r) / 1.0 * 1.5 / bounce.time_step()));
  const HostParticles q = bounce.particles_by_id();
  EXPECT_NEAR(q.vel[0].y, -0.6, 1e-3);
  EXPECT_NEAR(q.vel[0].z, -0.8, 1e-3);
}

// A box lifted at 0.1 m/s carries the spheres resting on its floor: after
// 0.5 s (50 mm of lift) none is lost, all are inside the moved box, and they
// rise at the box's speed (mean within 1%).
TEST(MovingWalls, LiftedBoxCarriesItsContents) {
  const Material m = material(1e7, 0.3, 2500.0, 0.5, 0.5);
  HostParticles p;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 3; ++k) p.add({0.005 + 0.0045 * i, 0.005 + 0.0045 * j, 0.0025 + 0.0045 * k}, {}, 0.002, 2500, 0, p.size());
  std::vector<Wall> walls;
  const Vec3 up{0, 0, 0.1};
  for (Vec3 n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}})
    for (Vec3 at : {Vec3{0, 0, 0}, Vec3{0.03, 0.03, 0.05}}) {
      Wall w;
      w.point = at;
      w.normal = n;
      w.motion.velocity = up;
      walls.push_back(w);
    }
  DemSettings s;
  s.time_step = 2e-5;
  s.skin = 0.001;
  DemSystem sys(p, walls, {m}, {}, s);
  sys.run(long(0.5 / s.time_step));
  const HostParticles q = sys.particles_by_id();
  ASSERT_EQ(q.size(), p.size());
  const double lift = 0.1 * sys.time();
  double vz = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_GT(q.pos[i].z, lift);
    EXPECT_LT(q.pos[i].z, lift + 0.05);
    EXPECT_GT(q.pos[i].x, 0.0);
    EXPECT_LT(q.pos[i].x, 0.03);
    vz += q.vel[i].z / double(q.size());
  }
  EXPECT_NEAR(vz, 0.1, 1e-3);
}
