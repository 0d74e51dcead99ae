#pragma once
// Materials per particle type and wall, and the per-pair contact properties
// derived from them (Hertz–Mindlin effective moduli, damping ratio).
#include <optional>
#include <string>
#include <vector>

#include "dem/pair_properties.hpp"

namespace winnow {

struct Material {
  std::string name;
  double young_modulus = 0.0;  // Pa
  double poisson_ratio = 0.0;
  double density = 0.0;  // kg/m^3
  double restitution = 0.0;
  double friction = 0.0;          // sliding (Coulomb) coefficient
  double rolling_friction = 0.0;  // rolling resistance coefficient (dimensionless)
};

// Replaces the combined restitution/friction of one pair of materials and
// chooses its contact sub-models ([[pair]], docs/case-file.md).
struct PairOverride {
  int material_a = 0, material_b = 0;
  std::optional<double> restitution, friction, rolling_friction;
  // The linear spring-dashpot for this pair, with its normal stiffness (N/m).
  std::optional<double> linear_stiffness;
  std::optional<TangentialModel> tangential;
  std::optional<RollingModel> rolling;  // else the case's ([contact] rolling_resistance)
  // JKR cohesion of this surface energy per surface (J/m^2).
  std::optional<double> surface_energy;
};

// Hertz–Mindlin effective moduli (Johnson 1985; as in LIGGGHTS/EDEM):
//   1/E* = (1-v1^2)/E1 + (1-v2^2)/E2,  1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2.
double effective_young_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);
// beta = ln e / sqrt(ln^2 e + pi^2) (Tsuji et al. 1992 damping ratio), -1 at e = 0.
double damping_ratio(double restitution);
// Contact duration of an undamped linear spring of `stiffness` between
// bodies of effective mass m_eff, pi sqrt(m*/k): the shortest a damped one
// lasts (damping lengthens it to pi / omega_d).
double linear_contact_duration(double stiffness, double m_eff);

// Combines two materials: moduli as above; restitution, sliding and rolling
// friction as the arithmetic mean (identical for equal materials), the
// rolling model `rolling` (the case's), then any override for that pair.
PairProperties combine(const Material& a, const Material& b, const std::vector<PairOverride>& overrides,
                       int index_a, int index_b, RollingModel rolling = RollingModel::none);

// Whether a run needs a rolling spring per pair: some pair uses the
// elastic-plastic model (the case's default or an override).
bool uses_rolling_springs(const std::vector<PairOverride>& overrides, RollingModel rolling);

// Row-major table of n x n pair properties for n materials.
std::vector<PairProperties> pair_table(const std::vector<Material>& materials,
                                       const std::vector<PairOverride>& overrides,
                                       RollingModel rolling = RollingModel::none);

}  // namespace winnow
