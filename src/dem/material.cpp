#include "dem/material.hpp"

#include <cmath>

namespace winnow {

double effective_young_modulus(const Material& a, const Material& b) {
  const double inv = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus +
                     (1.0 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus;
  return 1.0 / inv;
}

double effective_shear_modulus(const Material& a, const Material& b) {
  const double inv = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.young_modulus +
                     2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.young_modulus;
  return 1.0 / inv;
}

double damping_ratio(double restitution) {
  if (restitution <= 0.0) return -1.0;
  const double pi = 3.14159265358979323846;
  const double l = std::log(restitution);
  return l / std::sqrt(l * l + pi * pi);
}

PairProperties combine(const Material& a, const Material& b, const std::vector<PairOverride>& overrides,
                       int index_a, int index_b, RollingModel rolling) {
  PairProperties p;
  p.rolling_model = rolling;
  p.e_star = effective_young_modulus(a, b);
  p.g_star = effective_shear_modulus(a, b);
  p.restitution = 0.5 * (a.restitution + b.restitution);
  p.friction = 0.5 * (a.friction + b.friction);
  p.rolling_friction = 0.5 * (a.rolling_friction + b.rolling_friction);
  for (const PairOverride& o : overrides) {
    const bool match = (o.material_a == index_a && o.material_b == index_b) ||
                       (o.material_a == index_b && o.material_b == index_a);
    if (!match) continue;
    if (o.restitution) p.restitution = *o.restitution;
    if (o.friction) p.friction = *o.friction;
    if (o.rolling_friction) p.rolling_friction = *o.rolling_friction;
    if (o.linear_stiffness) {
      p.normal_model = NormalModel::linear;
      p.normal_stiffness = *o.linear_stiffness;
    }
    if (o.tangential) p.tangential_model = *o.tangential;
    if (o.rolling) p.rolling_model = *o.rolling;
    if (o.surface_energy) {
      p.cohesion = CohesionModel::jkr;
      p.surface_energy = *o.surface_energy;
      p.jkr_length = std::sqrt(3.14159265358979323846 * p.surface_energy / p.e_star);
    }
  }
  p.beta = damping_ratio(p.restitution);
  if (p.normal_model == NormalModel::linear) {
    // A damped linear oscillator of damping ratio zeta = -beta rebounds at
    // exactly e: gamma = 2 zeta sqrt(k m*). k_t = 2/7 k_n gives the normal
    // and tangential oscillations of a sphere the same period (Schafer,
    // Dippel & Wolf 1996, J. Phys. I France 6:5).
    p.tangential_stiffness = 2.0 / 7.0 * p.normal_stiffness;
    p.normal_damping_factor = -2.0 * p.beta * std::sqrt(p.normal_stiffness);
    p.tangential_damping_factor = -2.0 * p.beta * std::sqrt(p.tangential_stiffness);
    return p;
  }
  const double c = -2.0 * std::sqrt(5.0 / 6.0) * p.beta;
  p.normal_damping_factor = c * std::sqrt(2.0 * p.e_star);
  p.tangential_damping_factor = c * std::sqrt(8.0 * p.g_star);
  return p;
}

double linear_contact_duration(double stiffness, double m_eff) {
  const double pi = 3.14159265358979323846;
  return pi * std::sqrt(m_eff / stiffness);
}

bool uses_rolling_springs(const std::vector<PairOverride>& overrides, RollingModel rolling) {
  bool uses = rolling == RollingModel::elastic_plastic;
  for (const PairOverride& o : overrides) uses = uses || o.rolling == RollingModel::elastic_plastic;
  return uses;
}

std::vector<PairProperties> pair_table(const std::vector<Material>& materials,
                                       const std::vector<PairOverride>& overrides, RollingModel rolling) {
  const int n = static_cast<int>(materials.size());
  std::vector<PairProperties> table(std::size_t(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      table[std::size_t(i) * n + j] = combine(materials[i], materials[j], overrides, i, j, rolling);
  return table;
}

}  // namespace winnow
