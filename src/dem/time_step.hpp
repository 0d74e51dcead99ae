#pragma once
// Time-step limit from the Rayleigh wave: T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
// (Ning 1995; Li et al. 2005), G = E / (2 (1 + nu)). The default step is a fixed
// fraction of the Rayleigh time of the smallest (fastest) particle.
#include <string>
#include <vector>

#include "dem/material.hpp"
#include "dem/particles.hpp"

namespace winnow {

constexpr double default_rayleigh_fraction = 0.2;

double rayleigh_time(const Material& m, double radius);

// Smallest Rayleigh time over all particles.
double smallest_rayleigh_time(const HostParticles& p, const std::vector<Material>& materials);

// The step to use: the user's if given (>0), else fraction * T_R. Throws
// std::invalid_argument naming both numbers if the user's step exceeds T_R.
double choose_time_step(double user_dt, double fraction, double t_rayleigh);

}  // namespace winnow
