// Triangle-mesh walls: a flat wall made of many small triangles must give the
// same contact as the analytic plane wherever the sphere touches it (face,
// edge, corner), sliding and rolling across triangles must keep the springs,
// meshes must be binned, and moving meshes must move their surface.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <tuple>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "dem/time_step.hpp"
#include "dem_test_support.hpp"
#include "drivers/dem_run.hpp"
#include "formats/case_file.hpp"
#include "formats/checkpoint.hpp"
#include "formats/stl_reader.hpp"
#include "formats/toml_reader.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double g = 9.81;

// The square [-half, half]^2 at height z, n x n cells, each cut along its
// diagonal, so six triangles meet at every inner corner.
TriangleMesh square_mesh(double half, int n, double z, int material) {
  TriangleMesh m;
  m.name = "floor";
  m.material = material;
  const double h = 2.0 * half / n;
  auto at = [&](int i, int j) { return Vec3{-half + i * h, -half + j * h, z}; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.vertices.insert(m.vertices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.vertices.insert(m.vertices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

// Runs a scene step by step, recording the sphere's state.
struct Track {
  std::vector<double> fz;
  HostParticles last;
};
Track run_track(const Scene& s, long steps) {
  DemSystem sys = s.make();
  Track t;
  for (long k = 0; k < steps; ++k) {
    sys.step();
    t.fz.push_back(sys.particles_by_id().force[0].z);
  }
  t.last = sys.particles_by_id();
  return t;
}

// Sphere of glass-like stiffness dropped at 1 m/s onto z = 0 at (x, y): the
// analytic plane when `mesh` is false, else a 2 mm-triangle mesh.
Scene drop_scene(bool mesh, double x, double y) {
  Scene s;
  s.materials.push_back(material(7e10, 0.3, 2500.0, 0.5, 0.3));
  const double r = 2.5e-3;
  if (mesh)
    s.settings.meshes.push_back(square_mesh(0.02, 20, 0.0, 0));
  else
    s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.add_sphere({x, y, r + 1e-6}, {0, 0, -1.0}, r);
  s.settings.time_step = 0.05 * rayleigh_time(s.materials[0], r);
  return s;
}

}  // namespace

// Face interior, a cell edge, a diagonal edge and an inner corner shared by
// six triangles: the force history and the rebound equal the plane's within
// 1% (of the peak force, of the rebound speed).
TEST(MeshWalls, NormalImpactAnywhereOnTheMeshMatchesThePlane) {
  const Scene plane_scene = drop_scene(false, 0.0, 0.0);
  const long steps = long(5e-5 / plane_scene.settings.time_step);
  const Track ref = run_track(plane_scene, steps);
  double peak = 0.0;
  for (double f : ref.fz) peak = std::fmax(peak, f);
  ASSERT_GT(ref.last.vel[0].z, 0.4) << "the reference sphere must have rebounded";
  const double h = 2e-3;
  const std::pair<const char*, Vec3> spots[] = {{"face", {0.3 * h, 0.6 * h, 0}},
                                                {"cell edge", {0.5 * h, 0.0, 0}},
                                                {"diagonal edge", {0.4 * h, 0.4 * h, 0}},
                                                {"corner of six triangles", {0.0, 0.0, 0}},
                                                {"corner, off-centre mesh point", {3 * h, -2 * h, 0}}};
  for (const auto& [where, p] : spots) {
    const Track t = run_track(drop_scene(true, p.x, p.y), steps);
    double worst = 0.0;
    for (std::size_t k = 0; k < ref.fz.size(); ++k) worst = std::fmax(worst, std::fabs(t.fz[k] - ref.fz[k]));
    EXPECT_LT(worst, 0.01 * peak) << where;
    EXPECT_NEAR(t.last.vel[0].z, ref.last.vel[0].z, 0.01 * ref.last.vel[0].z) << where;
    EXPECT_LT(std::hypot(t.last.vel[0].x, t.last.vel[0].y), 1e-9) << where << ": no sideways kick";
  }
}

// A sphere finds its mesh cell by a dense index where the grid fits the
// budget and by a binary search of the listed cells otherwise: both must
// give the plane's impact on a face. The budget is 4 Mi cells or 16 times
// the triangle lists' entries: a flat 16 m square lists nearly every cell
// of its 3,200 x 3,200 grid and is indexed densely; the 40 mm square with
// one small triangle 16 m off spans a larger grid with few cells listed
// and is searched. The meshes are flat triangles in z = 0, whose closest
// point to the centre is its projection up to round-off, so the force
// histories agree with the plane's to 1e-9 of the peak (a wrong cell would
// miss the contact, or find it late, by far more).
TEST(MeshWalls, DenseAndSearchedCellIndexGiveThePlanesImpact) {
  const Scene plane_scene = drop_scene(false, 3e-4, 6e-4);
  const long steps = long(5e-5 / plane_scene.settings.time_step);
  const Track ref = run_track(plane_scene, steps);
  double peak = 0.0;
  for (double f : ref.fz) peak = std::fmax(peak, f);
  const double r = 2.5e-3;
  TriangleMesh far_apart = square_mesh(0.02, 20, 0.0, 0);
  far_apart.vertices.insert(far_apart.vertices.end(),
                            {Vec3{16.0, 16.0, 0.0}, Vec3{16.001, 16.0, 0.0}, Vec3{16.0, 16.001, 0.0}});
  const TriangleMesh small = square_mesh(0.02, 20, 0.0, 0), flat = square_mesh(8.0, 8, 0.0, 0);
  ASSERT_TRUE(MeshWalls({small}, r).indexed_densely(0));
  ASSERT_TRUE(MeshWalls({flat}, r).indexed_densely(0)) << "nearly every cell listed: within 16 x the lists";
  ASSERT_FALSE(MeshWalls({far_apart}, r).indexed_densely(0)) << "a grid as large, with few cells listed";
  ASSERT_FALSE(MeshWalls({small}, r, 0).indexed_densely(0)) << "no budget: searched";
  for (const TriangleMesh& m : {small, flat, far_apart}) {
    Scene s = drop_scene(true, 3e-4, 6e-4);
    s.settings.meshes = {m};
    const Track t = run_track(s, steps);
    double worst = 0.0;
    for (std::size_t k = 0; k < ref.fz.size(); ++k) worst = std::fmax(worst, std::fabs(t.fz[k] - ref.fz[k]));
    EXPECT_LT(worst, 1e-9 * peak) << "mesh of " << m.vertices.size() / 3 << " triangles";
  }
}

namespace {

// A sphere (R 5 mm) resting at its static overlap on z = 0 under gravity,
// launched with velocity v and spin w across the plane or a 2 mm-triangle mesh.
Scene rolling_scene(bool mesh, Vec3 start, Vec3 v, Vec3 w, double mu_r, RollingModel model) {
  Scene s;
  const double r = 5e-3;
  s.materials.push_back(material(1e8, 0.3, 2500.0, 0.5, 0.3, mu_r));
  if (mesh)
    s.settings.meshes.push_back(square_mesh(0.15, 150, 0.0, 0));
  else
    s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.settings.gravity = {0, 0, -g};
  s.settings.contact.rolling = model;
  const double m = sphere_mass(2500.0, r);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const double overlap = std::pow(3.0 * m * g / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
  s.add_sphere(start + Vec3{0, 0, r - overlap}, v, r, 0, w);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
  return s;
}

void expect_same_motion(const Scene& plane_scene, const Scene& mesh_scene, double seconds, const char* what) {
  const long steps = long(seconds / plane_scene.settings.time_step);
  DemSystem a = plane_scene.make(), b = mesh_scene.make();
  const Vec3 x0 = plane_scene.particles.pos[0];
  a.run(steps);
  b.run(steps);
  const HostParticles pa = a.particles_by_id(), pb = b.particles_by_id();
  const double travelled = norm(pa.pos[0] - x0);
  ASSERT_GT(travelled, 0.01) << what;
  EXPECT_LT(norm(pb.pos[0] - pa.pos[0]), 0.01 * travelled) << what;
  const double speed0 = norm(plane_scene.particles.vel[0]);
  EXPECT_LT(norm(pb.vel[0] - pa.vel[0]), 0.01 * speed0) << what;
  EXPECT_LT(5e-3 * norm(pb.omega[0] - pa.omega[0]), 0.01 * speed0) << what;
}

}  // namespace

// Sliding then rolling over ~50 triangles, along a line of edges and corners
// and obliquely: same path, speed and spin as on the plane within 1%; this
// needs the tangential spring to follow the contact from triangle to triangle.
TEST(MeshWalls, SlidingIntoRollingAcrossTrianglesMatchesThePlane) {
  for (const auto& [start, dir, what] :
       {std::tuple{Vec3{-0.1, 0.0, 0}, Vec3{1, 0, 0}, "along edges and corners"},
        std::tuple{Vec3{-0.1, -0.03, 0}, Vec3{std::cos(0.47), std::sin(0.47), 0}, "oblique"}}) {
    const Vec3 v = 1.0 * dir;
    expect_same_motion(rolling_scene(false, start, v, {}, 0.0, RollingModel::none),
                       rolling_scene(true, start, v, {}, 0.0, RollingModel::none), 0.12, what);
  }
}

// A sphere resting exactly on a corner shared by six triangles, nudged
// sideways at 1 mm/s and held from rolling away by a stiff elastic-plastic
// rolling spring (mu_r = 0.5): it sticks and oscillates on its tangential
// (Mindlin) and rolling springs, its contact hopping between the triangles
// around the corner. The springs must follow it: the path equals the
// plane's within 1% of the swing.
TEST(MeshWalls, TangentialSpringFollowsTheContactAcrossTriangles) {
  const Vec3 v{1e-3, 0.5e-3, 0};
  const Scene flat = rolling_scene(false, {0, 0, 0}, v, {}, 0.5, RollingModel::elastic_plastic);
  const Scene mesh = rolling_scene(true, {0, 0, 0}, v, {}, 0.5, RollingModel::elastic_plastic);
  DemSystem a = flat.make(), b = mesh.make();
  double swing = 0.0, worst = 0.0;
  const long steps = long(5e-3 / a.time_step());
  for (long k = 0; k < steps; ++k) {
    a.step();
    b.step();
    const Vec3 xa = a.particles_by_id().pos[0], xb = b.particles_by_id().pos[0];
    swing = std::fmax(swing, std::hypot(xa.x, xa.y));
    worst = std::fmax(worst, std::hypot(xb.x - xa.x, xb.y - xa.y));
  }
  ASSERT_GT(swing, 1e-8);
  ASSERT_LT(swing, 1e-6) << "it should stick, not slide or roll away";
  EXPECT_LT(worst, 0.01 * swing) << "swing " << swing;
}

// Rolling resistance: the constant-torque and the elastic-plastic (spring)
// models stop the sphere where they do on the plane, within 1%.
TEST(MeshWalls, RollingResistanceStopsWhereItDoesOnThePlane) {
  const double v0 = 0.1, r = 5e-3;
  const Vec3 start{-0.05, 0.013, 0}, dir{std::cos(0.3), std::sin(0.3), 0};
  const Vec3 spin = (v0 / r) * cross(Vec3{0, 0, 1}, dir);  // rolling without slip
  for (RollingModel model : {RollingModel::constant_torque, RollingModel::elastic_plastic}) {
    const double t_stop = v0 / (5.0 / 7.0 * 0.05 * g);
    expect_same_motion(rolling_scene(false, start, v0 * dir, spin, 0.05, model),
                       rolling_scene(true, start, v0 * dir, spin, 0.05, model), 1.5 * t_stop,
                       model == RollingModel::constant_torque ? "constant torque" : "elastic-plastic");
  }
}

// A sphere dropped exactly onto a convex ridge (two faces meeting at 160
// degrees along the x axis) touches only the shared edge: one contact, not
// two, so it rebounds straight up as from a plane.
TEST(MeshWalls, ConvexRidgeCountsTheSharedEdgeOnce) {
  const double slope = std::tan(10.0 * pi / 180.0), L = 0.02;
  TriangleMesh roof;
  roof.name = "roof";
  const Vec3 a{-L, 0, 0}, b{L, 0, 0}, c{L, L, -L * slope}, d{-L, L, -L * slope}, e{L, -L, -L * slope},
      f{-L, -L, -L * slope};
  roof.vertices = {a, b, c, a, c, d, a, e, b, a, f, e};
  Scene ridge = drop_scene(false, 0.001, 0.0);
  ridge.walls.clear();
  ridge.settings.meshes.push_back(roof);
  const Scene flat = drop_scene(false, 0.001, 0.0);
  const long steps = long(5e-5 / flat.settings.time_step);
  const Track ref = run_track(flat, steps), t = run_track(ridge, steps);
  EXPECT_NEAR(t.last.vel[0].z, ref.last.vel[0].z, 0.01 * ref.last.vel[0].z);
  double peak_ref = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < ref.fz.size(); ++k) {
    peak_ref = std::fmax(peak_ref, ref.fz[k]);
    peak = std::fmax(peak, t.fz[k]);
  }
  EXPECT_NEAR(peak, peak_ref, 0.01 * peak_ref);
}

// In a concave corner of a mesh box a sphere pushed into the corner settles
// where it does in a corner of three analytic planes (within 1e-3 R).
TEST(MeshWalls, ConcaveCornerHoldsTheSphereLikeThreePlanes) {
  const double r = 5e-3, L = 0.03;
  auto corner_scene = [&](bool mesh) {
    Scene s;
    s.materials.push_back(material(1e7, 0.3, 2500.0, 0.3, 0.3));
    s.settings.gravity = (-g / std::sqrt(3.0)) * Vec3{1, 1, 1};
    if (mesh) {
      TriangleMesh m;  // three faces of the cube [0, L]^3 meeting at the origin
      m.name = "corner";
      const Vec3 o{0, 0, 0}, x{L, 0, 0}, y{0, L, 0}, z{0, 0, L}, xy{L, L, 0}, yz{0, L, L}, xz{L, 0, L};
      m.vertices = {o, x, xy, o, xy, y, o, y, yz, o, yz, z, o, z, xz, o, xz, x};
      s.settings.meshes.push_back(m);
    } else {
      for (const Vec3& n : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) s.walls.push_back(plane({0, 0, 0}, n, 0));
    }
    s.add_sphere({1.3 * r, 1.2 * r, 1.1 * r}, {}, r);
    s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
    return s;
  };
  DemSystem a = corner_scene(false).make(), b = corner_scene(true).make();
  const long steps = long(0.3 / a.time_step());
  a.run(steps);
  b.run(steps);
  const Vec3 xa = a.particles_by_id().pos[0], xb = b.particles_by_id().pos[0];
  EXPECT_LT(xa.x, r);  // it did reach the corner
  EXPECT_LT(norm(xb - xa), 1e-3 * r);
}

// Binning: a sphere tests the triangles of one cell only, and that number
// does not grow with the mesh: the same for 800 and 180,000 triangles.
TEST(MeshWalls, TrianglesTestedDoNotGrowWithTheMesh) {
  const double reach = 1e-3;
  const MeshWalls small({square_mesh(0.02, 20, 0.0, 0)}, reach);
  const MeshWalls big({square_mesh(0.3, 300, 0.0, 0)}, reach);
  EXPECT_EQ(small.triangle_count(0), 800u);
  EXPECT_EQ(big.triangle_count(0), 180000u);
  for (const Vec3& x : {Vec3{0.0003, 0.0007, 0.0009}, Vec3{-0.0051, 0.0042, 0.0002}}) {
    const std::size_t n_small = small.candidates_at(0, x), n_big = big.candidates_at(0, x);
    EXPECT_GT(n_small, 0u);
    EXPECT_LE(n_small, 60u);  // triangles within reach + half a cell diagonal: ~ pi (2.7 mm)^2 / 2 mm^2
    EXPECT_EQ(n_small, n_big);
  }
  EXPECT_EQ(big.candidates_at(0, {0.0, 0.0, 0.05}), 0u);  // far above: nothing to test
}

// A sphere rolling without slip on a turntable (spinning at W about its
// normal) circles at 2/7 W in the lab frame: its velocity turns at 2/7 W at
// constant speed (e.g. Weltner 1987, Am. J. Phys. 55, 937). Within 1%, for
// an analytic plane and a mesh, both rotating.
TEST(MeshWalls, SphereOnATurntableCirclesAtTwoSeventhsOfItsRate) {
  const double W = 2.0, seconds = 1.0;
  for (bool mesh : {false, true}) {
    const Vec3 x0{0.05, 0.0, 0.0};
    Scene s = rolling_scene(mesh, x0, W * cross(Vec3{0, 0, 1}, x0), {}, 0.0, RollingModel::none);
    s.materials[0].friction = 0.5;
    if (mesh) {
      s.settings.meshes[0].motion.omega = {0, 0, W};
    } else {
      s.walls[0].motion.omega = {0, 0, W};
    }
    DemSystem sys = s.make();
    sys.run(long(seconds / sys.time_step()));
    const Vec3 v = sys.particles_by_id().vel[0];
    const double v0 = W * 0.05;  // it starts moving along +y
    const double angle = std::atan2(cross(Vec3{0, v0, 0}, v).z, dot(Vec3{0, v0, 0}, v));
    EXPECT_NEAR(angle, 2.0 / 7.0 * W * seconds, 0.01 * 2.0 / 7.0 * W * seconds) << (mesh ? "mesh" : "plane");
    EXPECT_NEAR(norm(v), v0, 0.01 * v0) << (mesh ? "mesh" : "plane");
  }
}

// A vertical paddle turning at W about the z axis hits a resting sphere at
// distance rho (frictionless, e = 0.5, the normal force allowed to pull so
// that the rebound is exactly e): the sphere leaves at (1 + e) times the
// paddle's speed at the contact point, W sqrt(rho^2 - R^2), within 1%.
TEST(MeshWalls, TurningPaddleHitsASphereAtItsSurfaceSpeed) {
  const double W = 2.0, rho = 0.05, r = 5e-3, e = 0.5;
  for (bool mesh : {false, true}) {
    Scene s;
    s.materials.push_back(material(1e8, 0.3, 2500.0, e, 0.0));
    s.settings.contact.allow_attraction = true;
    const double start = -0.2;  // paddle angle at t = 0, behind the sphere at angle 0
    const Vec3 n{-std::sin(start), std::cos(start), 0}, u{std::cos(start), std::sin(start), 0};
    if (mesh) {
      TriangleMesh m;
      m.name = "paddle";
      const Vec3 p0 = 0.0 * u + Vec3{0, 0, -0.02}, p1 = 0.1 * u + Vec3{0, 0, -0.02}, p2 = 0.1 * u + Vec3{0, 0, 0.02},
                 p3 = Vec3{0, 0, 0.02};
      m.vertices = {p0, p1, p2, p0, p2, p3};
      m.motion.omega = {0, 0, W};
      s.settings.meshes.push_back(m);
    } else {
      Wall w = rectangle_z({0.05 * u.x, 0.05 * u.y, 0}, 0.05, 0.02, 0);
      w.normal = n;
      w.axis_u = u;
      w.axis_v = {0, 0, 1};
      w.motion.omega = {0, 0, W};
      s.walls.push_back(w);
    }
    s.add_sphere({rho, 0, 0}, {}, r);
    s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
    DemSystem sys = s.make();
    sys.run(long(0.15 / sys.time_step()));  // the paddle reaches it after ~0.1 s
    const Vec3 v = sys.particles_by_id().vel[0];
    const double expected = (1.0 + e) * W * std::sqrt(rho * rho - r * r);
    EXPECT_NEAR(norm(v), expected, 0.01 * expected) << (mesh ? "mesh" : "rectangle");
  }
}

// A closed mesh box lifted at 0.1 m/s carries the spheres resting in it:
// none falls out and they all move up with it.
TEST(MeshWalls, LiftedMeshBoxCarriesItsContents) {
  const double L = 0.02, r = 2e-3, lift = 0.1;
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.3, 0.5));
  s.settings.gravity = {0, 0, -g};
  TriangleMesh box;
  box.name = "box";
  const Vec3 c[8] = {{0, 0, 0}, {L, 0, 0}, {L, L, 0}, {0, L, 0}, {0, 0, L}, {L, 0, L}, {L, L, L}, {0, L, L}};
  const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& q : faces) box.vertices.insert(box.vertices.end(), {c[q[0]], c[q[1]], c[q[2]], c[q[0]], c[q[2]], c[q[3]]});
  box.motion.velocity = {0, 0, lift};
  s.settings.meshes.push_back(box);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.add_sphere({(0.2 + 0.3 * i) * L, (0.2 + 0.3 * j) * L, 1.2 * r}, {}, r);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], r);
  DemSystem sys = s.make();
  const double seconds = 0.3;
  sys.run(long(seconds / sys.time_step()));
  const HostParticles p = sys.particles_by_id();
  const double floor = lift * sys.time();
  ASSERT_EQ(p.size(), 9u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GT(p.pos[i].z, floor + 0.9 * r);
    EXPECT_LT(p.pos[i].z, floor + 1.1 * r);
    EXPECT_NEAR(p.vel[i].z, lift, 0.01 * lift);
  }
}

// Stop at step k, restart from the checkpoint, continue: the same bits as
// the uninterrupted run, with spheres sliding in a moving mesh.
TEST(MeshWalls, CheckpointRestartIsBitIdentical) {
  Scene s = rolling_scene(true, {-0.05, 0.01, 0}, {0.5, 0.2, 0}, {}, 0.05, RollingModel::elastic_plastic);
  s.add_sphere({0.05, -0.02, 6e-3}, {-0.3, 0.1, 0}, 5e-3);
  s.settings.meshes[0].motion.omega = {0, 0, 0.5};
  DemSystem a = s.make();
  a.run(700);
  const std::string path = (std::filesystem::temp_directory_path() / "winnow_mesh_restart.wnc").string();
  write_checkpoint(path, a.save());
  a.run(700);
  DemSystem b = s.make();
  b.restore(read_checkpoint(path));
  b.run(700);
  const HostParticles pa = a.particles_by_id(), pb = b.particles_by_id();
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(std::memcmp(&pa.pos[i], &pb.pos[i], sizeof(Vec3)), 0) << i;
    EXPECT_EQ(std::memcmp(&pa.omega[i], &pb.omega[i], sizeof(Vec3)), 0) << i;
  }
  std::remove(path.c_str());
}

// STL files: ASCII and binary give the same triangles, transformed on load
// (scale, then rotation, then translation); bad files are refused with the
// file name (and line, for ASCII).
TEST(MeshWalls, StlReadsAsciiAndBinaryWithTransformsAndRefusesBadFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::vector<Vec3> tri = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  const std::string ascii = (dir / "winnow_t_ascii.stl").string(), binary = (dir / "winnow_t_bin.stl").string();
  write_stl_ascii(ascii, tri);
  write_stl_binary(binary, tri);
  StlTransform t;
  t.scale = {2, 2, 2};
  t.rotation_axis = {0, 0, 1};
  t.rotation_degrees = 90.0;
  t.translation = {10, 0, 0};
  const std::vector<Vec3> a = read_stl(ascii, t), b = read_stl(binary, t);
  ASSERT_EQ(a.size(), 6u);
  ASSERT_EQ(b.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const Vec3 expected = Vec3{-2 * tri[k].y, 2 * tri[k].x, 2 * tri[k].z} + Vec3{10, 0, 0};
    EXPECT_LT(norm(a[k] - expected), 1e-12) << k;
    EXPECT_LT(norm(b[k] - expected), 1e-6) << k;  // binary STL stores floats
  }
  auto error_of = [](const std::string& path) {
    try {
      read_stl(path);
    } catch (const StlError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string bad = (dir / "winnow_t_bad.stl").string();
  std::FILE* f = std::fopen(bad.c_str(), "w");
  std::fputs("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0\n", f);
  std::fclose(f);
  EXPECT_NE(error_of(bad).find(bad + ":5: a vertex needs three numbers"), std::string::npos) << error_of(bad);
  std::filesystem::resize_file(binary, 84 + 50 + 20);  // truncated in the second triangle
  EXPECT_NE(error_of(binary).find("truncated"), std::string::npos) << error_of(binary);
  EXPECT_NE(error_of((dir / "winnow_no_such.stl").string()).find("cannot open"), std::string::npos);
  // Endless or unbounded inputs are refused before they are read: a device
  // (/dev/zero never ends), a folder, and a file above the 2 GiB bound (a
  // sparse file: its size, not its bytes, is what is checked).
  EXPECT_NE(error_of("/dev/zero").find("not a regular file"), std::string::npos) << error_of("/dev/zero");
  EXPECT_NE(error_of(dir.string()).find("not a regular file"), std::string::npos) << error_of(dir.string());
  const std::string huge = (dir / "winnow_t_huge.stl").string();
  std::FILE* h = std::fopen(huge.c_str(), "w");
  std::fclose(h);
  std::filesystem::resize_file(huge, (std::uintmax_t(2) << 30) + 1);
  EXPECT_NE(error_of(huge).find("more than the 2147483648"), std::string::npos) << error_of(huge);
  for (const std::string& p : {ascii, binary, bad, huge}) std::remove(p.c_str());
}

// A [[mesh]] table loads its STL relative to the case file with the
// transform, and `winnow dem` writes it for ParaView; a missing file, a
// rotating mesh without a pivot and a bad name are refused with the line.
TEST(MeshWalls, CaseFileLoadsMeshesAndRefusesBadOnes) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "winnow_mesh_case";
  std::filesystem::create_directories(dir);
  write_stl_binary((dir / "floor.stl").string(), square_mesh(50.0, 4, 0.0, 0).vertices);  // in mm
  const std::string head = R"([simulation]
end_time = 0.002
[[material]]
name = "glass"
young_modulus = 1e7
poisson_ratio = 0.3
density = 2500.0
restitution = 0.5
friction = 0.3
[[particles]]
material = "glass"
radius = 0.002
positions = [[0.0, 0.0, 0.0025]]
[output]
directory = "out"
[[mesh]]
)";
  auto write = [&](const std::string& mesh_keys) {
    std::ofstream((dir / "case.toml").string()) << head << mesh_keys;
    return (dir / "case.toml").string();
  };
  auto error_of = [&](const std::string& mesh_keys) {
    try {
      read_dem_case(write(mesh_keys));
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string good = "file = \"floor.stl\"\nmaterial = \"glass\"\nscale = 0.001\ntranslate = [0.0, 0.0, 0.0005]\n";
  const DemCase c = read_dem_case(write(good));
  ASSERT_EQ(c.settings.meshes.size(), 1u);
  EXPECT_EQ(c.settings.meshes[0].name, "floor");
  EXPECT_EQ(c.settings.meshes[0].triangle_count(), 32u);
  for (const Vec3& v : c.settings.meshes[0].vertices) {
    EXPECT_NEAR(v.z, 0.0005, 1e-12);
    EXPECT_LE(std::fabs(v.x), 0.05 + 1e-9);
  }
  EXPECT_NE(error_of("file = \"nope.stl\"\nmaterial = \"glass\"\n").find("case.toml:17:"), std::string::npos)
      << error_of("file = \"nope.stl\"\nmaterial = \"glass\"\n");
  EXPECT_NE(error_of("file = \"nope.stl\"\nmaterial = \"glass\"\n").find("cannot open"), std::string::npos);
  const std::string turning = good + "angular_velocity = [0.0, 0.0, 1.0]\n";
  EXPECT_NE(error_of(turning).find("needs a 'pivot'"), std::string::npos) << error_of(turning);
  EXPECT_NE(error_of(good + "name = \"my floor\"\n").find("[[mesh]] #1"), std::string::npos);

  // The run writes the mesh once, as polygons, next to the particles.
  const std::string path = write(good);
  const DemCase run_case = read_dem_case(path);
  std::FILE* quiet = std::fopen("/dev/null", "w");
  RunOptions options;
  options.output_directory = (dir / "out").string();
  run_dem_case(run_case, options, quiet);
  std::fclose(quiet);
  std::ifstream vtp((dir / "out" / "mesh_floor.vtp").string());
  const std::string text((std::istreambuf_iterator<char>(vtp)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("NumberOfPolys=\"32\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

// Insertion into a region that a mesh cuts through places no sphere across
// the mesh: every one of 300 is at least its radius from the sheet.
TEST(MeshWalls, InsertionAvoidsMeshWalls) {
  const double r = 1e-3;
  const MeshWalls sheet({square_mesh(0.05, 25, 0.0, 0)}, r);
  InsertionSpec spec;
  spec.size = SizeDistribution::fixed(2.0 * r);
  spec.density = 2500.0;
  spec.lo = {-0.02, -0.02, -0.01};
  spec.hi = {0.02, 0.02, 0.01};
  spec.count = 300;
  Inserter ins(spec);
  const HostParticles p = ins.insert(0.0, HostParticles{}, 0, {}, &sheet);
  ASSERT_EQ(p.size(), 300u);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_GE(std::fabs(p.pos[i].z), r) << i;
}
