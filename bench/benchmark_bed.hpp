#pragma once
// What the benchmarks share: the settled bed of bench/liggghts/bed.in
// (n spheres of d 4 mm, rho 2700, E 1e7 Pa, nu 0.3, e 0.9, mu 0.3,
// constant-torque rolling friction 0.01, on an 80 x 80 x ceil(n/6400) simple
// cubic lattice of 4.8 mm with +-0.3 mm jitter, in a 384 x 384 mm box of six
// plane walls at least 192 mm tall), and a wall-clock helper.
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "dem/material.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace winnow::bench {

struct LiggghtsBed {
  HostParticles particles;
  std::vector<Wall> walls;
  std::vector<Material> materials;
  double side = 0.384, height = 0.0;  // the box, m
};

inline LiggghtsBed liggghts_bed(long n) {
  LiggghtsBed b;
  Material m;
  m.name = "bed";
  m.young_modulus = 1e7;
  m.poisson_ratio = 0.3;
  m.density = 2700.0;
  m.restitution = 0.9;
  m.friction = 0.3;
  m.rolling_friction = 0.01;
  b.materials.push_back(m);
  const double spacing = 0.0048, r = 0.002;
  b.height = std::fmax(0.192, spacing * double((n + 6399) / 6400) + 0.01);
  std::mt19937_64 rng(15485863);
  std::uniform_real_distribution<double> jitter(-0.0003, 0.0003);
  for (long k = 0; k < n; ++k) {
    const long ix = k % 80, iy = (k / 80) % 80, iz = k / 6400;
    const Vec3 x{spacing * (double(ix) + 0.5) + jitter(rng), spacing * (double(iy) + 0.5) + jitter(rng),
                 spacing * (double(iz) + 0.5) + jitter(rng)};
    b.particles.add(x, {}, r, m.density, 0, k);
  }
  b.walls = box_planes({}, {b.side, b.side, b.height}, 0);
  return b;
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace winnow::bench
