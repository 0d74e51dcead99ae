#include "coupling/cell_coupling.hpp"

#include <fmt/format.h>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/parallel_for.hpp"
#include "coupling/overlap_volume.hpp"

namespace winnow {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Searches reach this much (relative) beyond the exact radius, so that the
// bins' own rounding (which bin a particle on a bin face went to) can never
// hide a particle that the exact pair test accepts.
constexpr double kReachMargin = 1e-6;

struct RadiusOf {
  const double* radius;
  WINNOW_HD double operator()(std::size_t i) const { return radius[i]; }
};

struct ValueOf {
  const double* v;
  WINNOW_HD double operator()(std::size_t i) const { return v[i]; }
};

struct IsFallback {
  const double* norm;
  WINNOW_HD std::size_t operator()(std::size_t k) const { return norm[k] > 0.0 ? 0 : 1; }
};

}  // namespace

// The particle_shares kernel: W = (1 - d²/h²)³ for d² < h², written as
// ((h² - d²)/h²)³ so that it is > 0 for every pair the test d² < h² accepts
// (h² - d² is then a positive double, however close the two are).
WINNOW_HD_INLINE double share_kernel(double d2, double h2) {
  const double t = (h2 - d2) / h2;
  return t * t * t;
}

const char* cell_coupling_mode_name(CellCouplingMode mode) {
  switch (mode) {
    case CellCouplingMode::sampling_sphere: return "sampling_sphere";
    case CellCouplingMode::particle_shares: return "particle_shares";
  }
  return "unknown";
}

bool parse_cell_coupling_mode(const char* name, CellCouplingMode& mode) {
  if (!name) return false;
  for (CellCouplingMode m : {CellCouplingMode::sampling_sphere, CellCouplingMode::particle_shares})
    if (std::strcmp(name, cell_coupling_mode_name(m)) == 0) {
      mode = m;
      return true;
    }
  return false;
}

CellCouplingResult::Host CellCouplingResult::download() const {
  Host h;
  void_fraction.copy_to_host(h.void_fraction);
  drag_coefficient.copy_to_host(h.drag_coefficient);
  source.copy_to_host(h.source);
  particle_velocity.copy_to_host(h.particle_velocity);
  return h;
}

CellCoupling::CellCoupling(const CellCouplingSettings& settings) : settings_(settings) {
  if (!(settings.support_ratio > 0.0) || !std::isfinite(settings.support_ratio))
    throw std::invalid_argument(
        fmt::format("cell coupling: the support ratio {} must be a positive number", settings.support_ratio));
}

void CellCoupling::set_mesh(const std::vector<Vec3>& centres, const std::vector<double>& volumes) {
  check_fluid_mesh(FluidMesh{centres, volumes});
  locator_ = CellLocator(centres);
  centre_.assign(centres);
  volume_.assign(volumes);
  std::vector<double> length(volumes.size());
  length_min_ = INFINITY;
  length_max_ = 0.0;
  centre_lo_ = centre_hi_ = centres[0];
  for (std::size_t c = 0; c < volumes.size(); ++c) {
    length[c] = std::cbrt(6.0 * volumes[c] / kPi);  // Eq. 8
    length_min_ = std::fmin(length_min_, length[c]);
    length_max_ = std::fmax(length_max_, length[c]);
    const Vec3 x = centres[c];
    centre_lo_ = {std::fmin(centre_lo_.x, x.x), std::fmin(centre_lo_.y, x.y), std::fmin(centre_lo_.z, x.z)};
    centre_hi_ = {std::fmax(centre_hi_.x, x.x), std::fmax(centre_hi_.y, x.y), std::fmax(centre_hi_.z, x.z)};
  }
  length_.assign(length);
  const std::size_t m = volumes.size();
  sum_solid_.resize(m);
  sum_k_.resize(m);
  sum_drag_.resize(m);
  sum_kv_.resize(m);
  fallback_start_.resize(m);
  fallback_end_.resize(m);
  reset();
}

void CellCoupling::reset() {
  sum_solid_.fill_zero();
  sum_k_.fill_zero();
  sum_drag_.fill_zero();
  sum_kv_.fill_zero();
  samples_ = 0;
}

void CellCoupling::compute(CellCouplingMode mode, const Particles& p, const ParticleFluidForces& forces,
                           CellCouplingResult& out, const PeriodicBox& box) {
  reset();
  accumulate(mode, p, forces, box);
  average(out);
}

void CellCoupling::accumulate(CellCouplingMode mode, const Particles& p, const ParticleFluidForces& forces,
                              const PeriodicBox& box) {
  if (volume_.empty()) throw std::logic_error("CellCoupling::accumulate before set_mesh");
  const std::size_t n = p.size();
  if (forces.drag_force.size() != n || forces.drag_coefficient.size() != n || forces.fluid_velocity.size() != n)
    throw std::invalid_argument(fmt::format("cell coupling: fluid forces for {} / {} / {} particles (drag, K, u), "
                                            "but there are {}",
                                            forces.drag_force.size(), forces.drag_coefficient.size(),
                                            forces.fluid_velocity.size(), n));
  fallbacks_ = 0;
  if (n > 0) {
    const double r_max = transform_reduce_index(n, RadiusOf{p.radius.data()}, 0.0, MaxOp{});
    // Bins: at least the largest diameter (the paper's particle grid), and
    // at least half the smallest search reach, so that a search covers a
    // few layers of well-filled bins rather than many nearly empty ones.
    // Any side gives the same result (every bin the search sphere touches
    // is visited: Eq. 11's ceil(L / L_p) layers and more where needed).
    const double reach_min = mode == CellCouplingMode::sampling_sphere ? 0.5 * length_min_ + r_max
                                                                       : settings_.support_ratio * length_min_;
    const double bin = std::fmax(2.0 * r_max, 0.5 * reach_min);
    bins_.build(p.pos.data(), p.radius.data(), n, bin > 0.0 ? bin : 1.0, box);
    if (mode == CellCouplingMode::sampling_sphere) {
      accumulate_sampling_sphere(forces);
    } else {
      share_normalisation(box);
      accumulate_particle_shares(forces);
    }
    device_synchronize("cell coupling");
  }
  ++samples_;
}

void CellCoupling::accumulate_sampling_sphere(const ParticleFluidForces& forces) {
  const ParticleBinsView view = bins_.view();
  const Vec3* centre = centre_.data();
  const double* length = length_.data();
  const Vec3* drag = forces.drag_force.data();
  const double* coeff = forces.drag_coefficient.data();
  const Vec3* u_at = forces.fluid_velocity.data();
  double* sum_solid = sum_solid_.data();
  double* sum_k = sum_k_.data();
  Vec3* sum_drag = sum_drag_.data();
  Vec3* sum_kv = sum_kv_.data();
  parallel_for(volume_.size(), [=] WINNOW_HD(std::size_t c) {
    const Vec3 xc = centre[c];
    const double R = 0.5 * length[c];  // sampling sphere of diameter L_c (Eqs. 8, 11)
    double solid = 0.0, k_sum = 0.0;
    Vec3 f_sum{0, 0, 0}, kv_sum{0, 0, 0};
    const double* radius = view.radius;
    const int* index = view.index;
    view.for_each_candidate(xc, (R + view.max_radius) * (1.0 + kReachMargin), [&](int s, Vec3 y) {
      const double r = radius[s];
      const double d = sqrt(exact_distance2(y, xc));
      if (d >= R + r) return;
      const double v = sphere_sphere_overlap_volume(R, r, d);  // V(p ∩ S_c), Eq. 10
      const double alpha = v / sphere_volume(r);              // α_j of Eq. 12
      const int i = index[s];
      solid += v;
      f_sum += alpha * drag[i];
      k_sum += alpha * coeff[i];
      kv_sum += alpha * (coeff[i] * u_at[i] - drag[i]);  // α K v, v the velocity the drag saw
    });
    sum_solid[c] += solid;
    sum_k[c] += k_sum;
    sum_drag[c] += f_sum;
    sum_kv[c] += kv_sum;
  });
}

void CellCoupling::share_normalisation(const PeriodicBox& box) {
  const std::size_t n = bins_.size();
  support2_.resize(n);
  norm_.resize(n);
  host_.resize(n);
  const ParticleBinsView view = bins_.view();
  const CellLocatorView tree = locator_.view();
  const double* length = length_.data();
  const double ratio = settings_.support_ratio;
  const Vec3 lo = centre_lo_, hi = centre_hi_;
  const bool px = box.periodic[0], py = box.periodic[1], pz = box.periodic[2];
  double* support2 = support2_.data();
  double* norm_of = norm_.data();
  int* host_of = host_.data();
  // One sorted slot per thread; the slot's particle sums Σ_c W over every
  // (cell, image) pair with exact_distance2(image, centre) < h², in the
  // tree's order, image by image.
  parallel_for(n, [=] WINNOW_HD(std::size_t k) {
    const Vec3 x = view.pos[k];  // wrapped, exactly as the bins hand it out
    const int host = nearest_cell(tree, x).cell;
    const double h = ratio * length[host];
    const double h2 = h * h;
    // Images that can come within h of a centre: on a periodic axis, the
    // shifts that bring x into the centres' range widened by h (plus one
    // each way against rounding; the exact test below decides).
    int k_lo[3] = {0, 0, 0}, k_hi[3] = {0, 0, 0};
    const double xs[3] = {x.x, x.y, x.z}, los[3] = {lo.x, lo.y, lo.z}, his[3] = {hi.x, hi.y, hi.z};
    const double ps[3] = {view.period.x, view.period.y, view.period.z};
    const bool pd[3] = {px, py, pz};
    for (int d = 0; d < 3; ++d)
      if (pd[d]) {
        k_lo[d] = int(ceil((los[d] - h - xs[d]) / ps[d])) - 1;
        k_hi[d] = int(floor((his[d] + h - xs[d]) / ps[d])) + 1;
      }
    double z = 0.0;
    for (int kz = k_lo[2]; kz <= k_hi[2]; ++kz)
      for (int ky = k_lo[1]; ky <= k_hi[1]; ++ky)
        for (int kx = k_lo[0]; kx <= k_hi[0]; ++kx) {
          // The same shift and the same addition as ParticleBinsView::for_each_bin.
          const Vec3 shift{px ? double(kx) * ps[0] : 0.0, py ? double(ky) * ps[1] : 0.0,
                           pz ? double(kz) * ps[2] : 0.0};
          const Vec3 y = x + shift;
          const double gx = y.x < lo.x ? lo.x - y.x : (y.x > hi.x ? y.x - hi.x : 0.0);
          const double gy = y.y < lo.y ? lo.y - y.y : (y.y > hi.y ? y.y - hi.y : 0.0);
          const double gz = y.z < lo.z ? lo.z - y.z : (y.z > hi.z ? y.z - hi.z : 0.0);
          if (gx * gx + gy * gy + gz * gz > h2 * (1.0 + kReachMargin)) continue;  // no centre within h
          for_each_cell_within(tree, y, h2, [&](int, double d2) { z += share_kernel(d2, h2); });
        }
    support2[k] = h2;
    norm_of[k] = z;
    host_of[k] = host;
  });
  support_max_ = n ? std::sqrt(transform_reduce_index(n, ValueOf{support2}, 0.0, MaxOp{})) : 0.0;

  // Particles with no centre within reach go wholly to their nearest cell:
  // sorted by that cell (stable, so by slot within a cell), each cell's run
  // written by its first and last entry.
  fallback_start_.fill_zero();
  fallback_end_.fill_zero();
  fallbacks_ = n ? transform_reduce_index(n, IsFallback{norm_of}, std::size_t(0), SumOp{}) : 0;
  if (fallbacks_ == 0) return;
  const int cells = int(volume_.size());
  fallback_key_.resize(n);
  fallback_slot_.resize(n);
  int* key = fallback_key_.data();
  int* slot = fallback_slot_.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t k) {
    key[k] = norm_of[k] > 0.0 ? cells : host_of[k];
    slot[k] = int(k);
  });
  stable_sort_by_key(key, slot, n);
  int* start = fallback_start_.data();
  int* end = fallback_end_.data();
  const std::size_t m = fallbacks_;  // the fallback entries come first
  parallel_for(m, [=] WINNOW_HD(std::size_t q) {
    if (q == 0 || key[q] != key[q - 1]) start[key[q]] = int(q);
    if (q + 1 == m || key[q + 1] != key[q]) end[key[q]] = int(q + 1);
  });
}

void CellCoupling::accumulate_particle_shares(const ParticleFluidForces& forces) {
  const ParticleBinsView view = bins_.view();
  const Vec3* centre = centre_.data();
  const double* support2 = support2_.data();
  const double* norm_of = norm_.data();
  const int* fb_start = fallback_start_.data();
  const int* fb_end = fallback_end_.data();
  const int* fb_slot = fallback_slot_.data();
  const Vec3* drag = forces.drag_force.data();
  const double* coeff = forces.drag_coefficient.data();
  const Vec3* u_at = forces.fluid_velocity.data();
  double* sum_solid = sum_solid_.data();
  double* sum_k = sum_k_.data();
  Vec3* sum_drag = sum_drag_.data();
  Vec3* sum_kv = sum_kv_.data();
  const double reach = support_max_ * (1.0 + kReachMargin);
  parallel_for(volume_.size(), [=] WINNOW_HD(std::size_t c) {
    const Vec3 xc = centre[c];
    double solid = 0.0, k_sum = 0.0;
    Vec3 f_sum{0, 0, 0}, kv_sum{0, 0, 0};
    const double* radius = view.radius;
    const int* index = view.index;
    auto add = [&](int s, double w) {
      const int i = index[s];
      solid += w * sphere_volume(radius[s]);
      f_sum += w * drag[i];
      k_sum += w * coeff[i];
      kv_sum += w * (coeff[i] * u_at[i] - drag[i]);
    };
    // The pair test of share_normalisation, against the h² it stored.
    view.for_each_candidate(xc, reach, [&](int s, Vec3 y) {
      const double h2 = support2[s];
      const double d2 = exact_distance2(y, xc);
      if (!(d2 < h2)) return;
      const double z = norm_of[s];
      if (!(z > 0.0)) return;
      add(s, share_kernel(d2, h2) / z);
    });
    for (int q = fb_start[c]; q < fb_end[c]; ++q) add(fb_slot[q], 1.0);
    sum_solid[c] += solid;
    sum_k[c] += k_sum;
    sum_drag[c] += f_sum;
    sum_kv[c] += kv_sum;
  });
}

void CellCoupling::average(CellCouplingResult& out) const {
  if (samples_ == 0) throw std::logic_error("CellCoupling::average without an accumulated sample");
  finish_average(out);
}

void CellCoupling::finish_average(CellCouplingResult& out) const {
  const std::size_t m = volume_.size();
  out.void_fraction.resize(m);
  out.drag_coefficient.resize(m);
  out.source.resize(m);
  out.particle_velocity.resize(m);
  const double* volume = volume_.data();
  const double* sum_solid = sum_solid_.data();
  const double* sum_k = sum_k_.data();
  const Vec3* sum_drag = sum_drag_.data();
  const Vec3* sum_kv = sum_kv_.data();
  double* eps = out.void_fraction.data();
  double* beta = out.drag_coefficient.data();
  Vec3* source = out.source.data();
  Vec3* vbar = out.particle_velocity.data();
  const double inv_samples = 1.0 / double(samples_);
  parallel_for(m, [=] WINNOW_HD(std::size_t c) {
    const double v = volume[c];
    const double k = sum_k[c];
    const double per_volume = inv_samples / v;
    eps[c] = 1.0 - sum_solid[c] * inv_samples / v;
    beta[c] = k * per_volume;
    source[c] = -per_volume * sum_drag[c];  // on the fluid: minus the drag on the particles
    vbar[c] = k > 0.0 ? (1.0 / k) * sum_kv[c] : Vec3{0, 0, 0};
  });
  device_synchronize("cell coupling average");
}

}  // namespace winnow
