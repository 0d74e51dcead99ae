// The DEM side of the coupling driven by a prescribed fluid field: host
// cells, fluid velocity at the particles (Eq. 9), sub-stepping (Eq. 13) and
// the fluid force (Eqs. 5-6) with a known outcome.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>

#include "coupling/fluid_coupling.hpp"
#include "dem/time_step.hpp"
#include "coupling_test_support.hpp"
#include "dem_test_support.hpp"
#include "validation_table.hpp"

using namespace winnow;
using namespace winnow::test;
using winnow::validation::ValidationTable;

namespace {

// n^3 cubic cells of side h from the origin: centres and volumes.
FluidMesh cube_mesh(int n, double h) { return uniform_box_mesh(n, n, n, h); }

FluidState still_fluid(std::size_t cells, double density, double viscosity, Vec3 gravity) {
  FluidState s;
  s.velocity.assign(cells, Vec3{});
  Mat3 zero;
  for (double& g : zero.m) g = 0.0;
  s.velocity_gradient.assign(cells, zero);
  s.pressure_gradient.assign(cells, density * gravity);  // hydrostatic: grad P = rho_f g
  s.density = density;
  s.viscosity = viscosity;
  return s;
}

}  // namespace

// A 100 um sphere (rho_p 3000) released in still fluid (rho_f 10, mu 1e-4
// Pa s, hydrostatic pressure gradient) with the Schiller-Naumann law falls
// at its terminal velocity 0.1373 m/s (docs/verification-references.md) within 1%: weight,
// buoyancy from -V grad P and drag balance.
TEST(FluidCoupling, SingleSphereReachesItsTerminalVelocity) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 3000.0, 0.5, 0.3));
  s.settings.gravity = {0, 0, -9.81};
  s.add_sphere({0.02, 0.02, 0.035}, {}, 50e-6);
  // No contacts, so no Rayleigh limit: the step only has to resolve the
  // drag relaxation time rho_p d^2 / (18 mu) = 17 ms.
  s.settings.time_step = 1e-4;
  DemSystem dem = s.make();
  CouplingSettings cs;
  cs.drag.kind = DragLawKind::schiller_naumann;
  FluidCoupling coupling(dem, cs);
  const FluidMesh mesh = cube_mesh(4, 0.01);
  coupling.set_mesh(mesh, 1e-3);
  EXPECT_EQ(coupling.substeps(), 10);
  coupling.set_fluid(still_fluid(mesh.size(), 10.0, 1e-4, s.settings.gravity));
  for (int step = 0; step < 150; ++step) coupling.advance();  // 0.15 s, ~9 relaxation times
  const HostParticles p = dem.particles_by_id();
  EXPECT_NEAR(-p.vel[0].z, 0.1373, 0.01 * 0.1373);
  EXPECT_NEAR(dem.time(), 0.15, 1e-9);
}

namespace {

// Each law's drag on a single sphere (void fraction 1) at slip v, written
// from the papers' correlations, not from coupling/drag_law.hpp.
double single_sphere_drag(DragLawKind kind, double d, double rho, double mu, double v) {
  const double re = rho * d * v / mu, stokes = 3.0 * pi * mu * d * v, dynamic = 0.5 * rho * v * v * pi * d * d / 4.0;
  switch (kind) {
    case DragLawKind::gidaspow:  // Wen & Yu (1966) at eps = 1: Schiller & Naumann's C_d
    case DragLawKind::schiller_naumann:  // Schiller & Naumann (1933), Newton's 0.44 above Re 1000
      return re < 1000.0 ? stokes * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44 * dynamic;
    case DragLawKind::di_felice:  // Dallavalle (1948): C_d = (0.63 + 4.8 / sqrt(Re))^2
      return std::pow(0.63 + 4.8 / std::sqrt(re), 2.0) * dynamic;
    case DragLawKind::beetstra:  // Beetstra et al. (2007) at solid fraction 0
      return stokes * (1.0 + 0.413 * re / 24.0 * (1.0 + 8.4 * std::pow(re, -0.343)) / (1.0 + 1.0 / std::sqrt(re)));
  }
  return NAN;
}

// The slip at which that drag balances weight less buoyancy, by bisection.
double settling_velocity(DragLawKind kind, double d, double rho_p, double rho_f, double mu, double g) {
  const double net_weight = (rho_p - rho_f) * g * pi / 6.0 * d * d * d;
  double lo = 0.0, hi = 100.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (single_sphere_drag(kind, d, rho_f, mu, mid) < net_weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// Settling of single glass spheres (rho 2500) in air (rho 1.2, mu 1.8e-5)
// at particle Reynolds numbers 0.13 to 1060, for each drag law against its
// own single-sphere correlation. Each sphere starts falling at U in gas
// rising at U, the correlation's settling velocity (slip 2 U), with a
// hydrostatic pressure gradient, and is stepped for 20 of its relaxation
// times v_t / g (the linearised approach is faster still above Stokes'
// regime): it then moves at U - v_t, where v_t is the coupling's settling
// velocity. The cells are 40 m, so that the sphere never leaves them and the
// void fraction is 1 to 1e-12. Tolerance 1e-5: what is left of the start
// after 20 relaxation times is e^-20 = 2e-9 of U, and the law must equal
// its correlation to rounding; the 1 % of the test above let a mistaken
// digit of a constant or an exponent through.
TEST(FluidCoupling, SettlingVelocityFromRe0p1To1000MatchesEachLawsSingleSphereCorrelation) {
  const double rho_p = 2500.0, rho_f = 1.2, mu = 1.8e-5, g = 9.81;
  ValidationTable table("settling_velocity", {"law", "diameter", "reynolds", "correlation", "winnow", "tolerance"});
  for (DragLawKind kind : kAllDragLaws)
    for (double d : {30e-6, 65e-6, 0.16e-3, 0.48e-3, 1.6e-3}) {
      const double u = settling_velocity(kind, d, rho_p, rho_f, mu, g), tau = u / g;
      Scene s;
      s.materials.push_back(material(1e7, 0.3, rho_p, 0.5, 0.3));
      s.settings.gravity = {0, 0, -g};
      s.add_sphere({40, 40, 40}, {0, 0, -u}, 0.5 * d);
      s.settings.time_step = tau / 20.0;
      DemSystem dem = s.make();
      CouplingSettings cs;
      cs.drag.kind = kind;
      FluidCoupling coupling(dem, cs);
      const FluidMesh mesh = cube_mesh(2, 40.0);
      coupling.set_mesh(mesh, tau / 20.0);
      FluidState fluid = still_fluid(mesh.size(), rho_f, mu, s.settings.gravity);
      fluid.velocity.assign(mesh.size(), Vec3{0, 0, u});
      coupling.set_fluid(fluid);
      for (int step = 0; step < 400; ++step) coupling.advance();
      const double v_t = u - dem.particles_by_id().vel[0].z;
      table.add({double(int(kind)), d, rho_f * d * u / mu, u, v_t, 1e-5});
      EXPECT_NEAR(v_t, u, 1e-5 * u) << drag_law_name(kind) << ", d = " << d << " m, Re = " << rho_f * d * u / mu;
    }
}

// Eq. 13: the DEM step inside a CFD step is dt_F / ceil(dt_F / dt_P), and
// one advance() moves the DEM clock by exactly dt_F.
TEST(FluidCoupling, SubStepsDivideTheFluidStep) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 3000.0, 0.5, 0.3));
  s.add_sphere({0.005, 0.005, 0.005}, {}, 1e-3);
  s.settings.time_step = 3e-5;
  DemSystem dem = s.make();
  FluidCoupling coupling(dem, CouplingSettings{});
  const FluidMesh mesh = cube_mesh(2, 0.005);
  coupling.set_mesh(mesh, 1e-3);
  EXPECT_EQ(coupling.substeps(), 34);  // ceil(1e-3 / 3e-5) = ceil(33.3)
  EXPECT_DOUBLE_EQ(dem.time_step(), 1e-3 / 34);
  coupling.set_fluid(still_fluid(mesh.size(), 1.2, 1.8e-5, {}));
  coupling.advance();
  EXPECT_EQ(dem.step_count(), 34);
  EXPECT_NEAR(dem.time(), 1e-3, 1e-15);
}

// Eq. 9 on a linear field u = u0 + G x (given per cell as u0 + G x_c with
// gradient G): the fluid velocity at every particle is u0 + G x_p exactly,
// whichever cell hosts it; the host cell is the one with the nearest centre;
// the drag force is K (u_p - v_p) with K from the drag law.
TEST(FluidCoupling, FluidVelocityAtParticlesUsesTheCellGradient) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  const Vec3 spots[] = {{0.0013, 0.0071, 0.0042}, {0.0069, 0.0011, 0.0088}, {0.0051, 0.0049, 0.0050}};
  for (const Vec3& x : spots) s.add_sphere(x, {0.01, -0.02, 0.03}, 2e-4);
  s.settings.time_step = 1e-6;
  DemSystem dem = s.make();
  CouplingSettings cs;
  cs.drag.kind = DragLawKind::gidaspow;
  FluidCoupling coupling(dem, cs);
  const FluidMesh mesh = cube_mesh(5, 0.002);
  coupling.set_mesh(mesh, 1e-6);
  FluidState f = still_fluid(mesh.size(), 1.2, 1.8e-5, {});
  const Vec3 u0{0.3, -0.1, 0.7};
  Mat3 g;
  const double G[9] = {2.0, 0.5, -1.0, 0.0, 3.0, 0.25, 1.5, -2.0, 0.1};
  for (int k = 0; k < 9; ++k) g.m[k] = G[k];
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    f.velocity[c] = u0 + g * mesh.centres[c];
    f.velocity_gradient[c] = g;
  }
  coupling.set_fluid(f);  // evaluates the forces at the current state
  const FluidCoupling::ParticleReport r = coupling.particle_report();
  const HostParticles p = dem.particles_by_id();
  ASSERT_EQ(r.id.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 expected = u0 + g * p.pos[i];
    EXPECT_LT(norm(r.fluid_velocity[i] - expected), 1e-12) << i;
    int nearest = 0;
    for (std::size_t c = 1; c < mesh.size(); ++c)
      if (norm2(mesh.centres[c] - p.pos[i]) < norm2(mesh.centres[std::size_t(nearest)] - p.pos[i])) nearest = int(c);
    EXPECT_EQ(r.host_cell[i], nearest) << i;
    const Vec3 slip = expected - p.vel[i];
    const double k = drag_coefficient(cs.drag, r.void_fraction[i], 4e-4, 1.2, 1.8e-5, norm(slip));
    EXPECT_LT(norm(r.drag_force[i] - k * slip), 1e-12 * norm(k * slip)) << i;
  }
}

// Bad input is refused with a message that names the cell.
TEST(FluidCoupling, RefusesBadMeshesAndFields) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  s.add_sphere({0.001, 0.001, 0.001}, {}, 2e-4);
  s.settings.time_step = 1e-6;
  DemSystem dem = s.make();
  FluidCoupling coupling(dem, CouplingSettings{});
  FluidMesh mesh = cube_mesh(2, 0.002);
  mesh.volumes[3] = 0.0;
  try {
    coupling.set_mesh(mesh, 1e-4);
    FAIL() << "accepted a zero volume";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fluid cell 3"), std::string::npos) << e.what();
  }
  mesh.volumes[3] = 8e-9;
  coupling.set_mesh(mesh, 1e-4);
  FluidState f = still_fluid(mesh.size(), 1.2, 1.8e-5, {});
  f.velocity[5].y = NAN;
  try {
    coupling.set_fluid(f);
    FAIL() << "accepted NaN";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fluid cell 5"), std::string::npos) << e.what();
  }
  // Scalars: positive is not enough, infinite ones are refused by name.
  for (const bool density : {true, false}) {
    FluidState g = still_fluid(mesh.size(), density ? INFINITY : 1.2, density ? 1.8e-5 : INFINITY, {});
    try {
      coupling.set_fluid(g);
      FAIL() << "accepted an infinite " << (density ? "density" : "viscosity");
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(density ? "fluid density inf" : "fluid viscosity inf"), std::string::npos)
          << e.what();
    }
  }
}

// Through the driver, conservative mode: after a CFD step the cells hold the
// particles' whole volume and the reaction to their whole drag (round-off),
// for a jittered bed in a uniform upward gas flow on a stretched mesh.
TEST(FluidCoupling, CellFieldsConserveSolidVolumeAndMomentum) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  const double r = 4e-4;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i)
        s.add_sphere({2e-3 + i * 1e-3 + jitter(rng), 2e-3 + j * 1e-3 + jitter(rng), 2e-3 + k * 1e-3 + jitter(rng)},
                     {0, 0, 0.01 * jitter(rng) / 1e-4}, r);
  s.settings.time_step = 2e-6;
  DemSystem dem = s.make();
  CouplingSettings cs;  // Gidaspow, particle shares
  FluidCoupling coupling(dem, cs);
  FluidMesh mesh;  // 5 x 5 x 5 cells of widths growing along each axis
  const double w[5] = {1.6e-3, 1.8e-3, 2.0e-3, 2.2e-3, 2.4e-3};
  double z0 = 0.0;
  for (int k = 0; k < 5; z0 += w[k], ++k) {
    double y0 = 0.0;
    for (int j = 0; j < 5; y0 += w[j], ++j) {
      double x0 = 0.0;
      for (int i = 0; i < 5; x0 += w[i], ++i) {
        mesh.centres.push_back({x0 + 0.5 * w[i], y0 + 0.5 * w[j], z0 + 0.5 * w[k]});
        mesh.volumes.push_back(w[i] * w[j] * w[k]);
      }
    }
  }
  coupling.set_mesh(mesh, 2e-5);
  FluidState f = still_fluid(mesh.size(), 1.2, 1.8e-5, {0, 0, -9.81});
  for (Vec3& u : f.velocity) u = {0.0, 0.0, 0.5};
  coupling.set_fluid(f);
  coupling.advance();
  const CellCouplingResult::Host cells = coupling.cell_results().download();
  const FluidCoupling::ParticleReport parts = coupling.particle_report();
  long double solid = 0.0, cell_solid = 0.0;
  Vec3 drag, reaction;
  for (std::size_t i = 0; i < parts.id.size(); ++i) {
    solid += 4.0L / 3.0L * pi * r * r * r;
    drag += parts.drag_force[i];
  }
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    cell_solid += (1.0L - cells.void_fraction[c]) * mesh.volumes[c];
    reaction += mesh.volumes[c] * cells.source[c];
  }
  EXPECT_LT(std::fabs(double(cell_solid / solid - 1.0L)), 1e-12);
  ASSERT_GT(drag.z, 0.0);  // the gas pushes the bed up
  EXPECT_LT(norm(reaction + drag), 1e-12 * norm(drag));
}

// The host cells that seed the next host-cell search follow their particles
// when the DEM re-sorts and compacts them (here: removing every third
// sphere, which renumbers the rest): each remaining sphere keeps its own
// host, not the host of whichever sphere now holds its old index.
TEST(FluidCoupling, HostCellsFollowTheParticlesThroughARebuild) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2500.0, 0.5, 0.3));
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> at(0.002, 0.038);
  for (int k = 0; k < 300; ++k) s.add_sphere({at(rng), at(rng), at(rng)}, {}, 1e-4);
  s.settings.time_step = 1e-5;
  DemSystem dem = s.make();
  FluidCoupling coupling(dem, CouplingSettings{});
  const FluidMesh mesh = cube_mesh(4, 0.01);
  coupling.set_mesh(mesh, 1e-5);
  coupling.set_fluid(still_fluid(mesh.size(), 1.2, 1.8e-5, {0, 0, 0}));
  coupling.advance();
  const FluidCoupling::ParticleReport before = coupling.particle_report();
  const std::vector<std::int64_t> order_before = dem.particles().id.to_host();
  std::vector<std::int64_t> doomed;
  for (std::int64_t id = 0; id < 300; id += 3) doomed.push_back(id);
  dem.remove_particles(doomed);
  ASSERT_EQ(dem.particles().size(), 200u);
  ASSERT_NE(dem.particles().id.to_host(), std::vector<std::int64_t>(order_before.begin(), order_before.begin() + 200))
      << "the removal must renumber the spheres for this test to mean anything";
  const FluidCoupling::ParticleReport after = coupling.particle_report();
  ASSERT_EQ(after.id.size(), 200u);
  std::map<std::int64_t, int> host_before;
  for (std::size_t k = 0; k < before.id.size(); ++k) host_before[before.id[k]] = before.host_cell[k];
  int distinct = 0;
  for (std::size_t k = 0; k < after.id.size(); ++k) {
    EXPECT_EQ(after.host_cell[k], host_before.at(after.id[k])) << "sphere " << after.id[k];
    distinct += after.host_cell[k] != after.host_cell[0];
  }
  EXPECT_GT(distinct, 100);  // the spheres are spread over the 64 cells
}

namespace {

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// A fluid at rest on a cube mesh of n^3 cells of side h, with its host-cell
// locator, as the fluid force reads it.
struct RestingFluid {
  FluidMesh mesh;
  CellLocator locator;
  DeviceArray<Vec3> centre, velocity, pressure_gradient;
  DeviceArray<Mat3> gradient;
  DeviceArray<double> void_fraction;
  RestingFluid(int n, double h) : mesh(cube_mesh(n, h)), locator(mesh.centres) {
    centre.assign(mesh.centres);
    velocity.assign(std::vector<Vec3>(mesh.size(), Vec3{0, 0, 0}));
    pressure_gradient.assign(std::vector<Vec3>(mesh.size(), Vec3{0, 0, -11.8}));
    Mat3 zero;
    for (double& g : zero.m) g = 0.0;
    gradient.assign(std::vector<Mat3>(mesh.size(), zero));
    void_fraction.assign(std::vector<double>(mesh.size(), 0.6));
  }
  FluidForceInputs inputs() const {
    FluidForceInputs in;
    in.cells = locator.view();
    in.fluid = FluidFieldView{centre.data(), velocity.data(), gradient.data(), pressure_gradient.data(), 1.2, 1.8e-5};
    in.cell_void_fraction = void_fraction.data();
    return in;
  }
};

}  // namespace

// The host search skipped inside each particle's margin
// (nearest_cell_margin2): 1,000 spheres at 0.5 m/s through an 8^3 mesh of
// 5 mm cells, bouncing off its box, 50 um a step for 300 steps (about 3
// cells each), one sphere in fifty re-entering unseeded (host -1) every 25
// steps. At every step every host is the brute-force nearest centre, while
// most particles were not searched (their anchor is not where they are):
// 81 % when this was written, asserted above 75 % (a sphere 1 % of a cell
// from its last search is inside its margin unless it is that near a face);
// and the hosts change, thousands of times, so a stale host could not pass.
TEST(FluidCoupling, HostsKeptInsideTheirMarginsAreTheNearestCentres) {
  const RestingFluid fluid(8, 0.005);
  const FluidMesh& mesh = fluid.mesh;
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> at(0.0, 0.04), dir(-1.0, 1.0);
  HostParticles h;
  for (int k = 0; k < 1000; ++k) {
    Vec3 v{dir(rng), dir(rng), dir(rng)};
    h.add({at(rng), at(rng), at(rng)}, (0.5 / norm(v)) * v, 1e-4, 2500.0, 0, k);
  }
  Particles p;
  p.upload(h);
  ParticleFluidForces out;
  long searched = 0, kept = 0, changes = 0;
  std::vector<int> last;
  for (int step = 0; step < 300; ++step) {
    FluidForceInputs in = fluid.inputs();
    if (step > 0) {
      in.previous_host = out.host_cell.data();
      in.host_anchor = out.host_anchor.data();
      in.host_margin2 = out.host_margin2.data();
    }
    compute_fluid_forces(p, in, out);
    const std::vector<int> host = out.host_cell.to_host();
    const std::vector<Vec3> anchor = out.host_anchor.to_host();
    for (std::size_t i = 0; i < h.size(); ++i) {
      int nearest = 0;
      for (std::size_t c = 1; c < mesh.size(); ++c)
        if (norm2(mesh.centres[c] - h.pos[i]) < norm2(mesh.centres[std::size_t(nearest)] - h.pos[i])) nearest = int(c);
      ASSERT_EQ(host[i], nearest) << "step " << step << " sphere " << i;
      if (step > 0) {
        const bool searched_now = anchor[i].x == h.pos[i].x && anchor[i].y == h.pos[i].y && anchor[i].z == h.pos[i].z;
        (searched_now ? searched : kept) += 1;
        changes += host[i] != last[i];
      }
    }
    last = host;
    // Drift 50 um, bounce off the box, and unseed one in fifty now and then.
    std::vector<int> seed = host;
    for (std::size_t i = 0; i < h.size(); ++i) {
      Vec3& x = h.pos[i];
      Vec3& v = h.vel[i];
      x += 1e-4 * v;
      if (x.x < 0.0 || x.x > 0.04) v.x = -v.x;
      if (x.y < 0.0 || x.y > 0.04) v.y = -v.y;
      if (x.z < 0.0 || x.z > 0.04) v.z = -v.z;
      if (step % 25 == 24 && i % 50 == 0) seed[i] = -1;
    }
    p.pos.assign(h.pos);
    out.host_cell.assign(seed);
  }
  std::printf("%ld host searches skipped, %ld made, %ld host changes\n", kept, searched, changes);
  EXPECT_GT(kept, 3 * searched);
  EXPECT_GT(changes, 2000);
}

// A sub-step without the record writes the same external force and leaves
// the record (drag, K, u_p, ε) as the last recorded evaluation left it.
TEST(FluidCoupling, UnrecordedEvaluationWritesOnlyTheForce) {
  const RestingFluid fluid(4, 0.01);
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> at(0.0, 0.04), speed(-0.3, 0.3);
  HostParticles h;
  for (int k = 0; k < 500; ++k)
    h.add({at(rng), at(rng), at(rng)}, {speed(rng), speed(rng), speed(rng)}, 1e-4, 2500.0, 0, k);
  Particles recorded, unrecorded;
  recorded.upload(h);
  unrecorded.upload(h);
  ParticleFluidForces a, b;
  compute_fluid_forces(unrecorded, fluid.inputs(), b);
  const std::vector<Vec3> drag_before = b.drag_force.to_host();
  const std::vector<double> k_before = b.drag_coefficient.to_host();
  for (Vec3& v : h.vel) v = -2.0 * v;  // another slip: another drag
  recorded.vel.assign(h.vel);
  unrecorded.vel.assign(h.vel);
  compute_fluid_forces(recorded, fluid.inputs(), a);
  FluidForceInputs quiet = fluid.inputs();
  quiet.record = false;
  compute_fluid_forces(unrecorded, quiet, b);
  EXPECT_TRUE(same_bits(unrecorded.ext_force.to_host(), recorded.ext_force.to_host()));
  EXPECT_EQ(b.host_cell.to_host(), a.host_cell.to_host());
  EXPECT_TRUE(same_bits(b.drag_force.to_host(), drag_before));
  EXPECT_EQ(b.drag_coefficient.to_host(), k_before);
  EXPECT_FALSE(same_bits(a.drag_force.to_host(), drag_before));
}
