// A fixed bed in a uniform upward gas flow (issue 4): the cell sources the
// DEM side returns, put through the gas momentum balance of model A in a
// steady uniform flow, 0 = -ε_c ∇P + S_c, give the pressure gradient
// ∇P_c = S_c / ε_c. Averaged over the cells it must equal Ergun's (1952)
//   -dP/dz = 150 μ (1-ε)² U / (ε³ d²) + 1.75 ρ (1-ε) U² / (ε³ d),
// U = ε u the superficial velocity, for the bed's mean void fraction ε,
// from 0.1 % below to 1 % above it. The beds fill a box periodic on all
// three axes, so ε is known exactly (1 - N V_p / V_box) and no wall
// disturbs it.
//
// Why one-sided: the cells' void fractions scatter about the mean, and
// Ergun's terms are convex in ε ((1-ε)²/ε³, (1-ε)/ε³), so the cell average
// of the gradient exceeds Ergun at the mean ε (Jensen's inequality) by
// about ½ (f''/f) σ² for a scatter σ of the cells' ε: f''/f ≈ 100 at
// ε = 0.67, so the RSA bed's measured +0.50 % is a scatter σ ≈ 0.01, and
// the FCC bed's +0.20 % one smaller still. The excess is never negative
// (0.1 % below allows for rounding of the sums) and stays under 1 % while
// σ < 0.014; a wrong factor, a lost particle share or a drag evaluated at
// the wrong void fraction (the paper's particle void fraction, printed
// below: +2 % to +6 %) fails it. (The former 3 % let the last through.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "coupling/fluid_coupling.hpp"
#include "coupling_test_support.hpp"
#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

constexpr double kDiameter = 1e-3;

struct Bed {
  std::vector<Vec3> centres;
  double side = 0.0;  // cubic periodic box [0, side)^3
  double void_fraction() const {
    return 1.0 - double(centres.size()) * pi / 6.0 * std::pow(kDiameter, 3) / std::pow(side, 3);
  }
};

// Random sequential addition: spheres dropped at random points, each kept
// only if it overlaps no earlier one (periodic images included), until
// `target` solid fraction. Random, isotropic, ε about 0.67.
Bed random_bed(double side, double target, unsigned seed) {
  Bed b;
  b.side = side;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> at(0.0, side);
  const std::size_t n = std::size_t(target * side * side * side / (pi / 6.0 * std::pow(kDiameter, 3)));
  PeriodicBox box;
  box.periodic[0] = box.periodic[1] = box.periodic[2] = true;
  box.hi = {side, side, side};
  while (b.centres.size() < n) {
    const Vec3 x{at(rng), at(rng), at(rng)};
    bool free = true;
    for (const Vec3& y : b.centres)
      if (norm2(box.minimum_image(x - y)) < kDiameter * kDiameter) {
        free = false;
        break;
      }
    if (free) b.centres.push_back(x);
  }
  return b;
}

// A face-centred cubic packing dilated to nearest-neighbour distance
// `spacing` diameters, each sphere jittered uniformly by up to half the gap
// on each axis (so none overlap): a dense bed, ε 0.45 at spacing 1.104.
Bed jittered_fcc_bed(int cells_per_side, double spacing, unsigned seed) {
  Bed b;
  const double a = spacing * kDiameter * std::sqrt(2.0);  // cubic FCC cell
  b.side = cells_per_side * a;
  std::mt19937_64 rng(seed);
  const double gap = (spacing - 1.0) * kDiameter;
  std::uniform_real_distribution<double> jitter(-0.5 * gap / std::sqrt(3.0), 0.5 * gap / std::sqrt(3.0));
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int k = 0; k < cells_per_side; ++k)
    for (int j = 0; j < cells_per_side; ++j)
      for (int i = 0; i < cells_per_side; ++i)
        for (const Vec3& o : basis)
          b.centres.push_back(a * (Vec3{double(i), double(j), double(k)} + o + Vec3{0.25, 0.25, 0.25}) +
                              Vec3{jitter(rng), jitter(rng), jitter(rng)});
  return b;
}

// n^3 cubic cells tiling [0, side)^3 (handed over as a plain list: the
// coupling does not know it is Cartesian).
FluidMesh tiling_mesh(int n, double side) { return uniform_box_mesh(n, n, n, side / n); }

struct Gas {
  double density, viscosity, superficial_velocity;
};

double ergun_gradient(double eps, const Gas& g) {
  const double U = g.superficial_velocity, d = kDiameter;
  return 150.0 * g.viscosity * (1 - eps) * (1 - eps) * U / (eps * eps * eps * d * d) +
         1.75 * g.density * (1 - eps) * U * U / (eps * eps * eps * d);
}

// The mean of -S_c,z / ε_c over the cells (volume-weighted): the bed's
// pressure gradient -dP/dz by model A's balance.
double pressure_gradient_from_sources(const Bed& bed, const Gas& gas, const CouplingSettings& cs, int cells) {
  Scene s;
  s.materials.push_back(material(1e7, 0.3, 2000.0, 0.5, 0.3));
  for (const Vec3& x : bed.centres) s.add_sphere(x, {}, 0.5 * kDiameter);
  s.settings.periodic.periodic[0] = s.settings.periodic.periodic[1] = s.settings.periodic.periodic[2] = true;
  s.settings.periodic.hi = {bed.side, bed.side, bed.side};
  s.settings.time_step = 1e-6;
  DemSystem dem = s.make();
  FluidCoupling coupling(dem, cs);
  const FluidMesh mesh = tiling_mesh(cells, bed.side);
  coupling.set_mesh(mesh, 1e-6);
  FluidState f;
  const double u = gas.superficial_velocity / bed.void_fraction();  // interstitial
  f.velocity.assign(mesh.size(), Vec3{0, 0, u});
  Mat3 zero;
  for (double& g : zero.m) g = 0.0;
  f.velocity_gradient.assign(mesh.size(), zero);
  f.pressure_gradient.assign(mesh.size(), Vec3{});
  f.density = gas.density;
  f.viscosity = gas.viscosity;
  coupling.set_fluid(f);      // fluid forces on the bed as it stands
  coupling.evaluate_cells();  // and their reaction per cell, without moving it
  const CellCouplingResult::Host out = coupling.cell_results().download();
  double sum = 0.0, volume = 0.0;
  for (std::size_t c = 0; c < mesh.size(); ++c) {
    sum += mesh.volumes[c] * (-out.source[c].z / out.void_fraction[c]);
    volume += mesh.volumes[c];
  }
  return sum / volume;
}

struct Case {
  const char* name;
  Bed bed;
  int cells;
};

std::vector<Case> beds() {
  return {{"random (RSA)", random_bed(10e-3, 0.33, 3), 4}, {"jittered FCC", jittered_fcc_bed(5, 1.104, 4), 4}};
}

// Ergun's packed-bed test (docs/verification-references.md): d 1 mm, gas ρ 10 kg/m³,
// μ 1.5e-3 Pa s, U 2-20 mm/s (viscous); and air at 0.5 m/s, where the
// inertial term is a third to a half of the total.
const Gas kGases[] = {{10.0, 1.5e-3, 0.002}, {10.0, 1.5e-3, 0.02}, {1.2, 1.8e-5, 0.5}};

}  // namespace

// The default coupling (Gidaspow, drag at the host cell's void fraction,
// conservative particle shares) returns Ergun's gradient, from 0.1 % below
// to 1 % above it (the top of this file says why).
// Printed beside it, not asserted: the paper's sampling-sphere cells (not
// conservative: on these cubic cells, 2.5 and 2 diameters wide, their
// spheres overlap and count some particles twice, measured 0.8-3% high) and
// the paper's drag at each particle's own sampling-sphere void fraction
// (Eq. 10; the sphere holds its own particle whole, so it reads the bed
// denser than it is: measured 2% high in the FCC bed, 6% in the RSA bed).
// docs/coupling.md quotes these numbers.
// A consistency test: the drag law's dense branch (Gidaspow's, below
// eps = 0.8) is Ergun's equation, so agreement checks the coupling's
// bookkeeping (shares, void fractions, sources, the momentum balance), not
// the drag. The drag's independent references are the single-sphere limits
// (tests/test_drag_law.cpp) and Wen & Yu's U_mf (tests/test_fluidization.cpp).
TEST(FixedBed, ConsistencySourcesGiveTheErgunPressureGradient) {
  for (const Case& c : beds()) {
    const double eps = c.bed.void_fraction();
    ASSERT_LT(eps, 0.8) << "the Gidaspow law must be on its Ergun branch";
    for (const Gas& g : kGases) {
      const double ergun = ergun_gradient(eps, g);
      const double measured = pressure_gradient_from_sources(c.bed, g, CouplingSettings{}, c.cells);
      CouplingSettings paper_cells, paper_drag;
      paper_cells.cell_mode = CellCouplingMode::sampling_sphere;
      paper_drag.drag_void_fraction = DragVoidFraction::particle;
      const double with_paper_cells = pressure_gradient_from_sources(c.bed, g, paper_cells, c.cells);
      const double with_paper_drag = pressure_gradient_from_sources(c.bed, g, paper_drag, c.cells);
      std::printf("  %s bed, eps %.4f, U %.3g m/s: Ergun -dP/dz %.6g Pa/m; from sources %+.2f%%, "
                  "with sampling-sphere cells %+.2f%%, with particle void fraction %+.2f%%\n",
                  c.name, eps, g.superficial_velocity, ergun, 100.0 * (measured / ergun - 1.0),
                  100.0 * (with_paper_cells / ergun - 1.0), 100.0 * (with_paper_drag / ergun - 1.0));
      EXPECT_GT(measured / ergun, 1.0 - 1e-3) << c.name << ", U " << g.superficial_velocity;
      EXPECT_LT(measured / ergun, 1.0 + 1e-2) << c.name << ", U " << g.superficial_velocity;
    }
  }
}
