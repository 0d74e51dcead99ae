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
  // -2 sqrt(5/6) beta sqrt(2 E*) and -2 sqrt(5/6) beta sqrt(8 G*): the damping
  // coefficients are these times sqrt(m* sqrt(R* overlap)).
  double normal_damping_factor = 0.0;
  double tangential_damping_factor = 0.0;
};

}  // namespace winnow
