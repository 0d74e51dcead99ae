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

// Runs longer than this many steps are refused: they would never finish
// (10^12 DEM steps of a single sphere take weeks), and a count beyond what
// a long holds would wrap.
constexpr double max_step_count = 1e12;

// Why running to `end_time` at steps of `dt` cannot work ("" if it can):
// more than max_step_count steps, or not even one.
std::string step_count_problem(double end_time, double dt);

}  // namespace winnow
