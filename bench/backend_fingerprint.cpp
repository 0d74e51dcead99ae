// Short deterministic cases whose numbers one back end must reproduce from
// another (scripts/gpu-check runs it on the CPU build and the CUDA build and
// scripts/compare_backends.py compares the two JSON files):
//  * the Chung & Ooi (2011) impacts 1-4 and a sphere sliding into rolling,
//    final velocities and spins after a fixed number of steps: "exact"
//    quantities, to agree to 1e-10 relative (docs/architecture.md, "GPU and
//    CPU results");
//  * a settling bed of the DEM benchmark (two 80 x 80 layers): contacts per
//    particle, kinetic energy and mean height after --bed-steps steps:
//    "statistic" quantities, whose trajectories diverge from the last bit on,
//    each with the tolerance stated beside it below.
// --perturb e shifts every initial position by e relative (a stand-in for a
// back end that rounds differently: the dry run of scripts/gpu-check
// compares an unperturbed and a perturbed CPU run with the same tolerances).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "benchmark_bed.hpp"
#include "core/device_memory.hpp"
#include "dem/dem_system.hpp"
#include "dem/material.hpp"
#include "dem/time_step.hpp"
#include "dem_test_support.hpp"

using namespace winnow;
using namespace winnow::test;

namespace {

struct Entry {
  std::string name, kind;
  double value, scale, tolerance;
};
std::vector<Entry> entries;
double perturbation = 0.0;

// `scale` is the magnitude against which a component near zero is judged.
void exact(const std::string& name, double value, double scale) { entries.push_back({name, "exact", value, scale, 1e-10}); }

void statistic(const std::string& name, double value, double tolerance) {
  entries.push_back({name, "statistic", value, std::fabs(value), tolerance});
}

void perturb(Scene& s) {
  for (Vec3& x : s.particles.pos) x = (1.0 + perturbation) * x;
}

void record_particle(const std::string& name, DemSystem& sys, std::size_t k, double v_scale, double w_scale) {
  const HostParticles p = sys.particles_by_id();
  exact(name + ".vx", p.vel[k].x, v_scale);
  exact(name + ".vy", p.vel[k].y, v_scale);
  exact(name + ".vz", p.vel[k].z, v_scale);
  exact(name + ".wx", p.omega[k].x, w_scale);
  exact(name + ".wy", p.omega[k].y, w_scale);
  exact(name + ".wz", p.omega[k].z, w_scale);
}

// Chung & Ooi test 1: glass spheres, R 10 mm, head-on at 10 m/s each; 3000
// steps of t_c / 2000 (through the contact and out).
void head_on() {
  Scene s;
  s.materials.push_back(material(48e9, 0.20, 2800.0, 1.0, 0.0));
  const double r = 0.010, v = 10.0;
  s.add_sphere({-r - 1e-6, 0, 0}, {v, 0, 0}, r);
  s.add_sphere({r + 1e-6, 0, 0}, {-v, 0, 0}, r);
  perturb(s);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  s.settings.time_step = hertz_impact(0.5 * sphere_mass(2800.0, r), 0.5 * r, e_star, 2 * v).duration / 2000.0;
  DemSystem sys = s.make();
  sys.run(3000);
  record_particle("chung_ooi_1", sys, 0, v, v / r);
}

// Test 2: aluminium, R 0.1 m onto a rigid plane at 0.2 m/s.
void sphere_plane() {
  Scene s;
  s.materials.push_back(material(70e9, 0.30, 2699.0, 1.0, 0.0));
  s.materials.push_back(rigid_like(s.materials[0]));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 1));
  const double r = 0.1, v = 0.2;
  s.add_sphere({0, 0, r + 1e-7}, {0, 0, -v}, r);
  perturb(s);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[1]);
  s.settings.time_step = hertz_impact(sphere_mass(2699.0, r), r, e_star, v).duration / 2000.0;
  DemSystem sys = s.make();
  sys.run(3000);
  record_particle("chung_ooi_2", sys, 0, v, v / r);
}

// Tests 3 and 4: alumina, R 2.5 mm at 3.9 m/s, incidence theta from the
// normal (0: test 3 with restitution e), 3000 steps of t_c / 2000.
void alumina_impact(const std::string& name, double theta_deg, double e, double mu) {
  Scene s;
  s.materials.push_back(material(380e9, 0.23, 4000.0, e, mu));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  const double r = 2.5e-3, v = 3.9, th = theta_deg * pi / 180.0;
  s.add_sphere({0, 0, r + 1e-9}, {v * std::sin(th), 0, -v * std::cos(th)}, r);
  perturb(s);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  s.settings.time_step = hertz_impact(sphere_mass(4000.0, r), r, e_star, v * std::cos(th)).duration / 2000.0;
  DemSystem sys = s.make();
  sys.run(3000);
  record_particle(name, sys, 0, v, v / r);
}

// A sphere (R 5 mm) sliding without spin at 1 m/s with mu 0.3 until past
// pure rolling (t = 2 v0 / (7 mu g) = 97 ms; run 120 ms).
void sliding_to_rolling() {
  const double radius = 5e-3, g = 9.81;
  Scene s;
  s.materials.push_back(material(1e8, 0.3, 2500.0, 0.5, 0.3));
  s.walls.push_back(plane({0, 0, 0}, {0, 0, 1}, 0));
  s.settings.gravity = {0, 0, -g};
  const double m = sphere_mass(2500.0, radius);
  const double e_star = effective_young_modulus(s.materials[0], s.materials[0]);
  const double overlap = std::pow(3.0 * m * g / (4.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  s.add_sphere({0, 0, radius - overlap}, {1.0, 0, 0}, radius);
  perturb(s);
  s.settings.time_step = 0.1 * rayleigh_time(s.materials[0], radius);
  DemSystem sys = s.make();
  sys.run(long(std::ceil(0.120 / s.settings.time_step)));
  record_particle("sliding_to_rolling", sys, 0, 1.0, 1.0 / radius);
  exact("sliding_to_rolling.x", sys.particles_by_id().pos[0].x, 0.05);
}

// The DEM benchmark's bed, two layers (12,800 spheres), settling from its
// lattice for `steps` steps of 6e-5 s. Tolerances: 4-6 times what shifting
// every position by 1e-13, -3e-14 or 1e-10 relative changed after the 2000
// steps on the CPU (measured 2026-12-21, bench/README.md: contacts per
// particle 0.18-0.48 %, mean height 0.3-1.7e-5, kinetic energy 0.02-0.57 %;
// the spread grows only slowly with the size of the shift, as in any
// chaotic flow, so a GPU's different rounding should stay inside it).
void settling_bed(long steps) {
  const bench::LiggghtsBed bed = bench::liggghts_bed(12800);
  HostParticles p = bed.particles;
  for (Vec3& x : p.pos) x = (1.0 + perturbation) * x;
  DemSettings s;
  s.time_step = 6e-5;
  s.skin = 0.001;
  s.gravity = {0, 0, -9.81};
  s.contact.rolling = RollingModel::constant_torque;
  DemSystem sys(p, bed.walls, bed.materials, {}, s);
  sys.run(steps);
  const Diagnostics d = sys.diagnostics();
  const HostParticles end = sys.particles_by_id();
  double z = 0.0;
  for (const Vec3& x : end.pos) z += x.z;
  const double n = double(end.size());
  statistic("settling_bed.contacts_per_particle", 2.0 * double(d.particle_contacts) / n, 0.02);
  statistic("settling_bed.mean_height", z / n, 1e-4);
  statistic("settling_bed.kinetic_energy", d.kinetic_energy, 0.03);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Winnow back-end fingerprint: numbers another back end must reproduce (JSON)"};
  long bed_steps = 2000;
  app.add_option("--perturb", perturbation, "Relative shift of every initial position");
  app.add_option("--bed-steps", bed_steps, "Steps of the settling bed")->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  head_on();
  sphere_plane();
  alumina_impact("chung_ooi_3_e0.5", 0.0, 0.5, 0.0);
  for (double th : {10.0, 30.0, 50.0, 70.0})
    alumina_impact("chung_ooi_4_" + std::to_string(int(th)) + "deg", th, 0.98, 0.092);
  sliding_to_rolling();
  if (bed_steps > 0) settling_bed(bed_steps);

  std::printf("{\"benchmark\":\"backend_fingerprint\",\"backend\":\"%s\",\"perturbation\":%.3g,\"entries\":[",
              backend_name(), perturbation);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Entry& e = entries[k];
    std::printf("%s\n{\"name\":\"%s\",\"kind\":\"%s\",\"value\":%.17g,\"scale\":%.17g,\"tolerance\":%.3g}",
                k ? "," : "", e.name.c_str(), e.kind.c_str(), e.value, e.scale, e.tolerance);
  }
  std::printf("]}\n");
  return 0;
}
