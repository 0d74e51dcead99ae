#pragma once
// Contact properties of one pair of materials, as the kernels read them.
namespace winnow {

struct PairProperties {
  double e_star = 0.0;  // effective Young's modulus E*
  double g_star = 0.0;  // effective shear modulus G*
  double beta = 0.0;    // damping ratio from the restitution coefficient (<= 0)
  double friction = 0.0;
  double rolling_friction = 0.0;
  double restitution = 0.0;  // kept for reports
};

}  // namespace winnow
