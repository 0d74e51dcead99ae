#pragma once
// Contact properties of one pair of materials, as the kernels read them:
// the sub-models the pair's contacts use (normal law, tangential, rolling,
// cohesion; docs/dem-physics.md, "Contact sub-models"), resolved once per
// run into this table, and the constants they need.
namespace winnow {

// The normal force law of a pair (docs/dem-physics.md, "Normal force laws").
enum class NormalModel : int {
  hertz = 0,   // Hertz-Mindlin, from the materials' moduli (the default)
  linear = 1,  // linear spring-dashpot of a given stiffness (Cundall & Strack 1979)
};

// The tangential force of a pair.
enum class TangentialModel : int {
  mindlin = 0,  // Mindlin spring with history, Coulomb-limited (the default)
  none = 1,     // no tangential force (frictionless contacts, no history kept)
};

// Rolling resistance (docs/dem-physics.md, "Rolling resistance").
enum class RollingModel : int {
  none = 0,
  constant_torque = 1,  // CDT: M = -mu_r R* |F_n| w_r/|w_r| (Zhou et al. 1999; Ai et al. 2011 model A)
  elastic_plastic = 2,  // EPSD: spring-dashpot capped at mu_r R* |F_n| (Ai et al. 2011 model C)
};

// Cohesion of a pair (docs/dem-physics.md, "JKR cohesion").
enum class CohesionModel : int {
  none = 0,
  jkr = 1,  // Johnson, Kendall & Roberts (1971) elastic adhesion of surface energy gamma (Hertz pairs only)
};

struct PairProperties {
  NormalModel normal_model = NormalModel::hertz;
  TangentialModel tangential_model = TangentialModel::mindlin;
  RollingModel rolling_model = RollingModel::none;
  CohesionModel cohesion = CohesionModel::none;
  // Linear model only: normal stiffness k_n (N/m) and tangential k_t = 2/7 k_n.
  double normal_stiffness = 0.0, tangential_stiffness = 0.0;
  double e_star = 0.0;  // effective Young's modulus E*
  double g_star = 0.0;  // effective shear modulus G*
  double beta = 0.0;    // damping ratio from the restitution coefficient (<= 0)
  double friction = 0.0;
  double rolling_friction = 0.0;
  double restitution = 0.0;  // kept for reports
  // JKR only: the surface energy gamma (J/m^2) of each surface (work of
  // adhesion 2 gamma), and sqrt(pi gamma / E*) (m^1/2), which its relations use.
  double surface_energy = 0.0, jkr_length = 0.0;
  // Hertz: -2 sqrt(5/6) beta sqrt(2 E*) and -2 sqrt(5/6) beta sqrt(8 G*), the
  // damping coefficients being these times sqrt(m* sqrt(R* overlap)).
  // Linear: -2 beta sqrt(k_n) and -2 beta sqrt(k_t), times sqrt(m*).
  double normal_damping_factor = 0.0;
  double tangential_damping_factor = 0.0;
};

}  // namespace winnow
