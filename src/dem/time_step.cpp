#include "dem/time_step.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

namespace winnow {

double rayleigh_time(const Material& m, double radius) {
  const double pi = 3.14159265358979323846;
  const double g = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return pi * radius * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

double smallest_rayleigh_time(const HostParticles& p, const std::vector<Material>& materials) {
  double t = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) t = std::fmin(t, rayleigh_time(materials.at(p.material[i]), p.radius[i]));
  return t;
}

std::string step_count_problem(double end_time, double dt) {
  const double steps = end_time / dt;
  if (!(steps <= max_step_count))
    return fmt::format("end_time {:g} s at a time step of {:.3g} s is {:.3g} steps; more than {:.0e} would never finish",
                       end_time, dt, steps, max_step_count);
  if (!(steps >= 1.0 - 1e-9))
    return fmt::format("the time step {:.3g} s is longer than end_time {:g} s: the run would take no step", dt,
                       end_time);
  return "";
}

double choose_time_step(double user_dt, double fraction, double t_rayleigh) {
  if (user_dt <= 0.0) return fraction * t_rayleigh;
  if (user_dt > t_rayleigh)
    throw std::invalid_argument(fmt::format(
        "time_step = {:.4g} s is above the Rayleigh time of the smallest particle, {:.4g} s: contacts would "
        "not be resolved and the run would blow up. Use time_step <= {:.4g} s (the default is {:.0f}% of it, "
        "{:.4g} s).",
        user_dt, t_rayleigh, t_rayleigh, default_rayleigh_fraction * 100.0, default_rayleigh_fraction * t_rayleigh));
  return user_dt;
}

}  // namespace winnow
