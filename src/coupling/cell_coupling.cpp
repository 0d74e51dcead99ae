#include "coupling/cell_coupling.hpp"

#include <fmt/format.h>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/algorithms.hpp"
#include "core/device_flag.hpp"
#include "core/parallel_for.hpp"
#include "coupling/overlap_volume.hpp"

namespace winnow {

namespace {

constexpr double kPi = 3.14159265358979323846;
// The pairs a particle may have for its walk to be kept between the two
// passes (more walk again): particle_shares at support ratio 1 on a cubic
// mesh gives 8 on average (the centres within 1.24 cells), rarely over 14.
constexpr int kKeptSharePairs = 16;
// Searches reach this much (relative) beyond the exact radius, so that the
// bins' own rounding (which bin a particle on a bin face went to) can never
// hide a particle that the exact pair test accepts.
constexpr double kReachMargin = 1e-6;

struct RadiusOf {
  const double* radius;
  WINNOW_HD double operator()(std::size_t i) const { return radius[i]; }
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
  download_into(h);
  return h;
}

void CellCouplingResult::download_into(Host& h) const {
  void_fraction.copy_to_host(h.void_fraction);
  drag_coefficient.copy_to_host(h.drag_coefficient);
  source.copy_to_host(h.source);
  particle_velocity.copy_to_host(h.particle_velocity);
}

CellCoupling::CellCoupling(const CellCouplingSettings& settings) : settings_(settings) {
  if (!(settings.support_ratio > 0.0) || !std::isfinite(settings.support_ratio))
    throw std::invalid_argument(
        fmt::format("cell coupling: the support ratio {} must be a positive number", settings.support_ratio));
}

void CellCoupling::set_mesh(const std::vector<Vec3>& centres, const std::vector<double>& volumes) {
  check_fluid_mesh(FluidMesh{centres, volumes});
  locator_ = CellLocator(centres);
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
    // at least half the smallest search reach, so that a sampling sphere's
    // search covers a few layers of well-filled bins rather than many nearly
    // empty ones. Any side gives the same result (every bin the search
    // sphere touches is visited: Eq. 11's ceil(L / L_p) layers and more
    // where needed). particle_shares searches no bins: they only give its
    // slots, in spatial order, which keeps its tree walks local in memory.
    const double reach_min = mode == CellCouplingMode::sampling_sphere ? 0.5 * length_min_ + r_max
                                                                       : settings_.support_ratio * length_min_;
    const double bin = std::fmax(2.0 * r_max, 0.5 * reach_min);
    bins_.build(p.pos.data(), p.radius.data(), n, bin > 0.0 ? bin : 1.0, box);
    if (mode == CellCouplingMode::sampling_sphere) {
      accumulate_sampling_sphere(forces);
    } else {
      // The fluid force has just found each particle's host cell: it seeds
      // the search for the nearest centre here (same answer, ties aside),
      // and with its margin decides it without a search.
      const bool seeded = forces.host_cell.size() == n;
      const bool margins = seeded && forces.host_anchor.size() == n && forces.host_margin2.size() == n;
      const int* seed = seeded ? forces.host_cell.data() : nullptr;
      share_normalisation(box, seed, margins ? forces.host_anchor.data() : nullptr,
                          margins ? forces.host_margin2.data() : nullptr);
      accumulate_particle_shares(forces);
    }
    device_synchronize("cell coupling");
  }
  ++samples_;
}

void CellCoupling::accumulate_sampling_sphere(const ParticleFluidForces& forces) {
  const ParticleBinsView view = bins_.view();
  const Vec3* centre = locator_.centres().data();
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

// Every (cell, image) pair of slot k's particle with exact_distance2(image,
// centre) < h²: visit(cell, d2), image by image (the periodic shifts that
// can bring it within h of a centre), each in the tree's order.
template <class Visit>
WINNOW_HD_INLINE void for_each_share_pair(const CellLocatorView& tree, Vec3 x, int host, double h2,
                                          const ShareImages& im, Visit&& visit) {
  const double h = sqrt(h2);
  // On a periodic axis, the shifts that bring x into the centres' range
  // widened by h (plus one each way against rounding; the exact test decides).
  int k_lo[3] = {0, 0, 0}, k_hi[3] = {0, 0, 0};
  const double xs[3] = {x.x, x.y, x.z}, los[3] = {im.lo.x, im.lo.y, im.lo.z}, his[3] = {im.hi.x, im.hi.y, im.hi.z};
  const double ps[3] = {im.period.x, im.period.y, im.period.z};
  for (int d = 0; d < 3; ++d)
    if (im.periodic[d]) {
      k_lo[d] = int(ceil((los[d] - h - xs[d]) / ps[d])) - 1;
      k_hi[d] = int(floor((his[d] + h - xs[d]) / ps[d])) + 1;
    }
  for (int kz = k_lo[2]; kz <= k_hi[2]; ++kz)
    for (int ky = k_lo[1]; ky <= k_hi[1]; ++ky)
      for (int kx = k_lo[0]; kx <= k_hi[0]; ++kx) {
        // The same shift and the same addition as ParticleBinsView::for_each_bin.
        const Vec3 shift{im.periodic[0] ? double(kx) * ps[0] : 0.0, im.periodic[1] ? double(ky) * ps[1] : 0.0,
                         im.periodic[2] ? double(kz) * ps[2] : 0.0};
        const Vec3 y = x + shift;
        const double gx = y.x < im.lo.x ? im.lo.x - y.x : (y.x > im.hi.x ? y.x - im.hi.x : 0.0);
        const double gy = y.y < im.lo.y ? im.lo.y - y.y : (y.y > im.hi.y ? y.y - im.hi.y : 0.0);
        const double gz = y.z < im.lo.z ? im.lo.z - y.z : (y.z > im.hi.z ? y.z - im.hi.z : 0.0);
        if (gx * gx + gy * gy + gz * gz > h2 * (1.0 + kReachMargin)) continue;  // no centre within h
        // The particle itself (no shift) from its host's neighbour list
        // when that reaches far enough; images, and the rest, from the tree.
        const bool unshifted = kx == 0 && ky == 0 && kz == 0;
        if (!(unshifted && for_each_cell_within_from(tree, y, h2, host, visit))) for_each_cell_within(tree, y, h2, visit);
      }
}

ShareImages CellCoupling::share_images(const PeriodicBox& box) const {
  ShareImages im;
  im.lo = centre_lo_;
  im.hi = centre_hi_;
  im.period = bins_.view().period;
  for (int d = 0; d < 3; ++d) im.periodic[d] = box.periodic[d];
  return im;
}

// Pass 1, one sorted slot per thread: the particle's support h² (from its
// nearest cell), Σ_c W over its pairs and how many pairs it has (one, its
// nearest cell, for a particle whose support holds no centre); the first
// kKeptSharePairs pairs kept for pass 2.
void CellCoupling::share_normalisation(const PeriodicBox& box, const int* seed, const Vec3* anchor,
                                       const double* margin2) {
  const std::size_t n = bins_.size();
  support2_.resize(n);
  norm_.resize(n);
  host_.resize(n);
  pair_count_.resize(n);
  kept_cell_.resize(n * kKeptSharePairs);
  kept_kernel_.resize(n * kKeptSharePairs);
  int* kept_cell = kept_cell_.data();
  double* kept_kernel = kept_kernel_.data();
  const ParticleBinsView view = bins_.view();
  const CellLocatorView tree = locator_.view();
  const Vec3* centres = locator_.centres().data();
  const int cells = int(locator_.cell_count());
  const double* length = length_.data();
  const double ratio = settings_.support_ratio;
  const ShareImages im = share_images(box);
  double* support2 = support2_.data();
  double* norm_of = norm_.data();
  int* host_of = host_.data();
  int* count_of = pair_count_.data();
  parallel_for(n, [=] WINNOW_HD(std::size_t k) {
    const Vec3 x = view.pos[k];  // wrapped, exactly as the bins hand it out
    const int i = view.index[k];
    const int s = seed ? seed[i] : -1;
    const int guess = s >= 0 && s < cells ? s : -1;
    const bool inside_margin = guess >= 0 && margin2 && inside_host_margin(x, anchor[i], margin2[i]);
    const int host = inside_margin ? guess : nearest_cell(tree, x, guess, guess >= 0 ? centres[guess] : Vec3{}).cell;
    const double h = ratio * length[host];
    const double h2 = h * h;
    double z = 0.0;
    int pairs = 0;
    for_each_share_pair(tree, x, host, h2, im, [&](int cell, double d2) {
      const double w = share_kernel(d2, h2);
      if (pairs < kKeptSharePairs) {
        kept_cell[std::size_t(pairs) * n + k] = cell;
        kept_kernel[std::size_t(pairs) * n + k] = w;
      }
      z += w;
      ++pairs;
    });
    support2[k] = h2;
    norm_of[k] = z;
    host_of[k] = host;
    count_of[k] = z > 0.0 ? pairs : 1;
  });
  fallbacks_ = n ? transform_reduce_index(n, IsFallback{norm_of}, std::size_t(0), SumOp{}) : 0;
  list_share_pairs(box);
}

// Pass 2: the pairs with their weights w = W / Σ W (or 1 for a fallback to
// the nearest cell), slot by slot, from pass 1's kept pairs (the same
// cells in the same order with the same W: the same bits as a second walk)
// or, for a particle with more, from a second walk; then sorted by cell
// (stable, so each cell's pairs stay in slot order) and each cell's run
// marked. Each cell then sums its own pairs in that fixed order: no
// atomics, and the same result for any thread count.
void CellCoupling::list_share_pairs(const PeriodicBox& box) {
  const std::size_t n = bins_.size();
  pair_start_.resize(n);
  const std::size_t total = exclusive_scan(pair_count_.data(), pair_start_.data(), n);
  pair_key_.resize(total);
  pair_order_.resize(total);
  pair_slot_.resize(total);
  pair_weight_.resize(total);
  const ParticleBinsView view = bins_.view();
  const CellLocatorView tree = locator_.view();
  const ShareImages im = share_images(box);
  const double* support2 = support2_.data();
  const double* norm_of = norm_.data();
  const int* host_of = host_.data();
  const int* start_of = pair_start_.data();
  int* key = pair_key_.data();
  int* order = pair_order_.data();
  int* slot = pair_slot_.data();
  double* weight = pair_weight_.data();
  const int* count_of = pair_count_.data();
  const int* kept_cell = kept_cell_.data();
  const double* kept_kernel = kept_kernel_.data();
  int* disagree = fill_mismatch_.data();
  // Each slot's pairs stay inside its row; a row not filled exactly (the
  // passes share exact_distance2, so a back end would have rounded the
  // same test two ways) is reported below.
  parallel_for(n, [=] WINNOW_HD(std::size_t k) {
    int q = start_of[k];
    const int end = q + count_of[k];
    const double z = norm_of[k], h2 = support2[k];
    auto emit = [&](int cell, double w) {
      if (q < end) {
        key[q] = cell;
        order[q] = q;
        slot[q] = int(k);
        weight[q] = w;
      }
      ++q;
    };
    if (!(z > 0.0)) {
      emit(host_of[k], 1.0);
    } else if (count_of[k] <= kKeptSharePairs) {  // the first pass's walk, kept: w = W / Σ W as below
      for (std::size_t j = 0; j < std::size_t(count_of[k]); ++j) emit(kept_cell[j * n + k], kept_kernel[j * n + k] / z);
    } else {
      for_each_share_pair(tree, view.pos[k], host_of[k], h2, im,
                          [&](int cell, double d2) { emit(cell, share_kernel(d2, h2) / z); });
    }
    if (q != end) raise_flag(disagree);
  });
  if (fill_mismatch_.raised())
    throw std::logic_error("cell coupling: the count and fill passes found different particle-cell pairs (a back "
                           "end rounded the same distance test two ways); please report this with the case");
  stable_sort_by_key(key, order, total);
  const std::size_t m = volume_.size();
  cell_pair_start_.resize(m);
  cell_pair_end_.resize(m);
  cell_pair_start_.fill_zero();
  cell_pair_end_.fill_zero();
  int* start = cell_pair_start_.data();
  int* end = cell_pair_end_.data();
  parallel_for(total, [=] WINNOW_HD(std::size_t q) {
    if (q == 0 || key[q] != key[q - 1]) start[key[q]] = int(q);
    if (q + 1 == total || key[q + 1] != key[q]) end[key[q]] = int(q + 1);
  });
}

void CellCoupling::accumulate_particle_shares(const ParticleFluidForces& forces) {
  const ParticleBinsView view = bins_.view();
  const int* start = cell_pair_start_.data();
  const int* end = cell_pair_end_.data();
  const int* order = pair_order_.data();
  const int* slot = pair_slot_.data();
  const double* weight = pair_weight_.data();
  const Vec3* drag = forces.drag_force.data();
  const double* coeff = forces.drag_coefficient.data();
  const Vec3* u_at = forces.fluid_velocity.data();
  double* sum_solid = sum_solid_.data();
  double* sum_k = sum_k_.data();
  Vec3* sum_drag = sum_drag_.data();
  Vec3* sum_kv = sum_kv_.data();
  parallel_for(volume_.size(), [=] WINNOW_HD(std::size_t c) {
    double solid = 0.0, k_sum = 0.0;
    Vec3 f_sum{0, 0, 0}, kv_sum{0, 0, 0};
    for (int q = start[c]; q < end[c]; ++q) {
      const int p = order[q], s = slot[p];
      const double w = weight[p];
      const int i = view.index[s];
      solid += w * sphere_volume(view.radius[s]);
      f_sum += w * drag[i];
      k_sum += w * coeff[i];
      kv_sum += w * (coeff[i] * u_at[i] - drag[i]);
    }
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
