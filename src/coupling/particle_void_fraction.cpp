#include "coupling/particle_void_fraction.hpp"

#include <cmath>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"

namespace winnow {

namespace {

struct RadiusOf {
  const double* radius;
  WINNOW_HD double operator()(std::size_t i) const { return radius[i]; }
};

}  // namespace

void compute_particle_void_fraction(const ParticleBins& bins, const Wall* walls, int n_walls,
                                    const VoidFractionSettings& settings, double* eps) {
  const ParticleBinsView view = bins.view();
  const double ratio = settings.sampling_ratio;
  const bool truncate = settings.truncate_at_walls && n_walls > 0;
  // One sorted slot per thread: neighbours are read from contiguous memory,
  // and each slot writes only its own particle's value.
  parallel_for(view.n, [=] WINNOW_HD(std::size_t k) {
    const Vec3 x = view.pos[k];
    const double R = ratio * view.radius[k];  // sampling radius: ratio times the particle radius
    SamplingRegion region;
    double fluid = sphere_volume(R);
    if (truncate) {
      region = sampling_region(walls, n_walls, x, R);
      fluid = sampling_fluid_volume(region, x, R);
    }
    double solid = 0.0;
    const double* radius = view.radius;
    view.for_each_candidate(x, R + view.max_radius, [&](int s, Vec3 y) {
      const double rj = radius[s];
      const double d = norm(y - x);
      if (d >= R + rj) return;
      if (truncate && !region.counts(x, y)) return;
      solid += sphere_sphere_overlap_volume(R, rj, d);
    });
    eps[view.index[k]] = fluid > 0.0 ? 1.0 - solid / fluid : 0.0;
  });
}

ParticleVoidFraction::ParticleVoidFraction(const VoidFractionSettings& settings) : settings_(settings) {
  if (!(settings.sampling_ratio > 0.0) || !std::isfinite(settings.sampling_ratio))
    throw std::invalid_argument("void fraction: the sampling ratio must be positive");
}

void ParticleVoidFraction::compute(const Particles& p, const std::vector<Wall>& walls, const PeriodicBox& box,
                                   DeviceArray<double>& eps) {
  const std::size_t n = p.size();
  eps.resize(n);
  if (n == 0) return;
  // Bins of the largest diameter (the paper's particle grid of 1-2
  // diameters); a sampling sphere of 3 diameters then searches two layers
  // of bins each way, fewer where its corners miss them.
  const double r_max = transform_reduce_index(n, RadiusOf{p.radius.data()}, 0.0, MaxOp{});
  bins_.build(p.pos.data(), p.radius.data(), n, r_max > 0.0 ? 2.0 * r_max : 1.0, box);
  walls_.assign(walls);
  compute_particle_void_fraction(bins_, walls_.data(), int(walls.size()), settings_, eps.data());
  device_synchronize("particle void fraction");
}

}  // namespace winnow
