#pragma once
// Per-cell void fraction and momentum source: what the DEM side sends back
// to the CFD code after a CFD step (He et al. 2020, section 2.2.2; DESIGN.md,
// "The coupling contract"). Two ways of mapping the particles onto the cells:
//
// * sampling_sphere — the paper (Eqs. 8, 10, 11, 12). Cell c samples a
//   sphere S_c of diameter L_c = (6 V_c / π)^(1/3) at its centre, so
//   V(S_c) = V_c exactly, and
//     ε_c = 1 - Σ_p V(p ∩ S_c) / V(S_c),
//     S_c = -Σ_p α_pc F_d,p / V(S_c),     α_pc = V(p ∩ S_c) / V_p,
//   with the exact lens volume of each particle. Local and smooth, but on a
//   general mesh the spheres of neighbouring cells overlap and leave gaps,
//   so Σ_c α_pc is not 1: solid volume and momentum are not conserved.
// * particle_shares — conservative. Particle p spreads its volume and drag
//   over the cells whose centres lie within h_p = support_ratio · L_host of
//   it (L_host the coupling length of its nearest cell), with weights
//     w_pc = W(|x_p - x_c| / h_p) / Σ_c' W(|x_p - x_c'| / h_p),
//     W(q) = (1 - q²)³ for q < 1 (C², compact),
//   or wholly to its nearest cell when no centre lies within h_p. Then
//     ε_c = 1 - Σ_p w_pc V_p / V_c,     S_c = -Σ_p w_pc F_d,p / V_c,
//   and Σ_c w_pc = 1 per particle, so Σ_c V_c (1 - ε_c) = Σ_p V_p and
//   Σ_c S_c V_c = -Σ_p F_d,p to round-off on any mesh.
//
// Sign: `source` is the force per unit volume ON THE FLUID (N/m³), the
// reaction to the drag on the particles: the paper's Eq. 2 subtracts its
// S_p (Eq. 12, which sums +F_d), so source = -S_p. Model A: only the drag
// F_d = K (u_p - v_p) goes into it, not the -V_p ∇P part (the fluid
// equation carries -ε ∇P itself).
//
// For a semi-implicit fluid solver, per cell (with the same shares s_pc,
// α_pc or w_pc):
//   drag_coefficient  β_c = Σ_p s_pc K_p / V_c                 (kg/(m³ s))
//   particle_velocity v̄_c = Σ_p s_pc K_p v_p / Σ_p s_pc K_p    (0 if no particle)
// where v_p is the particle velocity the drag was evaluated with
// (K_p v_p = K_p u_p - F_d,p exactly, taken from ParticleFluidForces). Then
//   source_c = -β_c (ū_c - v̄_c),   ū_c = Σ_p s_pc K_p u_p / Σ_p s_pc K_p,
// exactly, where u_p is the fluid velocity at the particle (Eq. 9), not
// the cell's u_c. The CFD side should use
//   S(u) = source_c - β_c (u - u_c*)
// with u_c* the cell velocity it sent for this step: implicit in β_c, and
// equal to source_c (the momentum the particles received) once the fluid
// velocity has converged to u_c*. The shorter S(u) = -β_c (u - v̄_c) is off
// by β_c (ū_c - u_c*) per cell and does not conserve momentum.
//
// Time averaging: compute() evaluates one instant (the driver calls it after
// the last DEM sub-step); or reset(), accumulate() after every sub-step,
// then average(): each field is then the mean of the per-sub-step sums
// (solid volume, drag, Σ s K, Σ s K v: v̄ is the K-weighted time mean).
//
// Results do not depend on the thread count, and there are no atomics.
// sampling_sphere: every cell sums its own particles in a fixed order (bins
// z, y, x, each bin in sorted order). particle_shares: each particle finds
// its (cell, image) pairs in the tree's fixed order and sums its own
// normalisation, keeping up to 16 of them; a second pass lists the pairs
// with their weights (from the kept ones, or walking again), a stable
// sort groups them by cell (in slot order within a cell), and every cell sums
// its own run. Both passes test each pair with the same expression
// (exact_distance2 < h_p²) against the same h_p², so they agree on every
// pair. The work is per pair, so it follows the particles, not the mesh: a
// cell far from every particle costs nothing.
//
// This header holds no kernels: include it anywhere. The kernels live in
// cell_coupling.cpp, a kernel file.
#include <cstddef>
#include <vector>

#include "core/device_array.hpp"
#include "core/device_flag.hpp"
#include "core/vec3.hpp"
#include "coupling/cell_locator.hpp"
#include "coupling/fluid_field.hpp"
#include "coupling/fluid_force.hpp"
#include "coupling/particle_bins.hpp"
#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"

namespace winnow {

enum class CellCouplingMode { sampling_sphere, particle_shares };

// particle_shares: what decides which periodic images of a particle can
// reach a cell centre (the centres' bounding box and the periods).
struct ShareImages {
  Vec3 lo, hi, period;
  bool periodic[3] = {false, false, false};
};

// Names for case files and messages: "sampling_sphere", "particle_shares".
const char* cell_coupling_mode_name(CellCouplingMode mode);
bool parse_cell_coupling_mode(const char* name, CellCouplingMode& mode);

struct CellCouplingSettings {
  // particle_shares: support radius of a particle's kernel over the coupling
  // length L = (6 V / π)^(1/3) of its nearest cell. 1 reaches the six face
  // neighbours of a cubic cell from its centre (the own cell keeps 0.795 of
  // a particle there; two cells get 0.478 each of one on their common
  // face); every point of a cube lies within 0.87 of a side of a centre, so
  // no particle inside a cubic mesh falls back to its nearest cell (below
  // about 0.7 those in the corners would).
  double support_ratio = 1.0;
};

// Per cell, in the order of the mesh given to set_mesh.
struct CellCouplingResult {
  DeviceArray<double> void_fraction;     // ε_c
  DeviceArray<double> drag_coefficient;  // β_c, kg/(m³ s)
  DeviceArray<Vec3> source;              // force per volume on the fluid, N/m³
  DeviceArray<Vec3> particle_velocity;   // v̄_c, m/s

  struct Host {
    std::vector<double> void_fraction, drag_coefficient;
    std::vector<Vec3> source, particle_velocity;
  };
  Host download() const;
  // The same into `h`, whose vectors keep their memory from the last call
  // (a server sends these every CFD step).
  void download_into(Host& h) const;
};

class CellCoupling {
 public:
  // Throws std::invalid_argument unless support_ratio is positive and finite.
  explicit CellCoupling(const CellCouplingSettings& settings = {});

  // The cells: centres and volumes (an unstructured list). Builds the k-d
  // tree of centres and each cell's coupling length, and clears any
  // accumulation. Throws std::invalid_argument for no cells, mismatched
  // sizes, non-finite centres or non-positive volumes.
  void set_mesh(const std::vector<Vec3>& centres, const std::vector<double>& volumes);
  void set_mesh(const FluidMesh& mesh) { set_mesh(mesh.centres, mesh.volumes); }

  // One evaluation: reset(), accumulate(), average(out). `forces` must be
  // the particles' fluid forces in their current order (same size);
  // `box` gives periodic images (as for the particle void fraction).
  void compute(CellCouplingMode mode, const Particles& p, const ParticleFluidForces& forces,
               CellCouplingResult& out, const PeriodicBox& box = {});

  // Time averaging over DEM sub-steps.
  void reset();
  void accumulate(CellCouplingMode mode, const Particles& p, const ParticleFluidForces& forces,
                  const PeriodicBox& box = {});
  // The mean over the samples accumulated since reset() (throws
  // std::logic_error when there are none).
  void average(CellCouplingResult& out) const;
  int samples() const { return samples_; }

  std::size_t cell_count() const { return volume_.size(); }
  const CellCouplingSettings& settings() const { return settings_; }
  const CellLocator& locator() const { return locator_; }
  // particle_shares: particles of the last accumulate() whose support held
  // no cell centre and that went wholly to their nearest cell.
  std::size_t fallback_particles() const { return fallbacks_; }
  const ParticleBins& bins() const { return bins_; }

  // Building blocks of accumulate(); public only because CUDA's extended
  // lambdas may not live in private member functions.
  void accumulate_sampling_sphere(const ParticleFluidForces& forces);
  // `seed`: each particle's host cell from its fluid force (input order,
  // -1 for none), where the nearest-centre search starts; null: none.
  // `anchor`, `margin2` (both or neither, with seed): the fluid force's ball
  // about each anchor in which the seed stays the nearest centre
  // (nearest_cell_margin2): a particle inside it is not searched.
  void share_normalisation(const PeriodicBox& box, const int* seed, const Vec3* anchor = nullptr,
                           const double* margin2 = nullptr);
  void list_share_pairs(const PeriodicBox& box);
  void accumulate_particle_shares(const ParticleFluidForces& forces);
  void finish_average(CellCouplingResult& out) const;

 private:
  CellCouplingSettings settings_;
  CellLocator locator_;
  DeviceArray<double> volume_, length_;  // V_c, L_c
  Vec3 centre_lo_, centre_hi_;           // bounding box of the centres
  double length_min_ = 0.0, length_max_ = 0.0;
  ParticleBins bins_;
  ShareImages share_images(const PeriodicBox& box) const;
  // particle_shares, per sorted slot of bins_: h_p², Σ_c W, nearest cell,
  // the number of its (cell, image) pairs and where they start.
  DeviceArray<double> support2_, norm_;
  DeviceArray<int> host_, pair_count_, pair_start_;
  // The first pass's pairs, kept for the second so that a particle with up
  // to kKeptSharePairs of them is walked once: pair j of slot k at j n + k
  // (consecutive slots side by side: coalesced on a GPU), its cell and W.
  DeviceArray<int> kept_cell_;
  DeviceArray<double> kept_kernel_;
  DeviceFlag fill_mismatch_;  // list_share_pairs disagreed with share_normalisation (never, with exact_math)
  // Per pair: cell (sorted), the pair's index before the sort, its slot and
  // weight w_pc; per cell the run [cell_pair_start, cell_pair_end) of the
  // sorted pairs.
  DeviceArray<int> pair_key_, pair_order_, pair_slot_, cell_pair_start_, cell_pair_end_;
  DeviceArray<double> pair_weight_;
  std::size_t fallbacks_ = 0;
  // Accumulated sums per cell: solid volume, Σ s F_d, Σ s K, Σ s K v.
  DeviceArray<double> sum_solid_, sum_k_;
  DeviceArray<Vec3> sum_drag_, sum_kv_;
  int samples_ = 0;
};

}  // namespace winnow
