#pragma once
// Contact properties of one pair of materials, as the kernels read them.
namespace winnow {

// The normal force law of a pair (docs/dem-physics.md, "Normal force laws").
enum class NormalModel : int {
  hertz = 0,   // Hertz-Mindlin, from the materials' moduli (the default)
  linear = 1,  // linear spring-dashpot of a given stiffness (Cundall & Strack 1979)
};

struct PairProperties {
  NormalModel normal_model = NormalModel::hertz;
  // Linear model only: normal stiffness k_n (N/m) and tangential k_t = 2/7 k_n.
  double normal_stiffness = 0.0, tangential_stiffness = 0.0;
  double e_star = 0.0;  // effective Young's modulus E*
  double g_star = 0.0;  // effective shear modulus G*
  double beta = 0.0;    // damping ratio from the restitution coefficient (<= 0)
  double friction = 0.0;
  double rolling_friction = 0.0;
  double restitution = 0.0;  // kept for reports
  // Hertz: -2 sqrt(5/6) beta sqrt(2 E*) and -2 sqrt(5/6) beta sqrt(8 G*), the
  // damping coefficients being these times sqrt(m* sqrt(R* overlap)).
  // Linear: -2 beta sqrt(k_n) and -2 beta sqrt(k_t), times sqrt(m*).
  double normal_damping_factor = 0.0;
  double tangential_damping_factor = 0.0;
};

}  // namespace winnow
