#pragma once
// What to tell a user whose DEM run went non-finite. The usual cause is a
// time step too long for the contact stiffness (against the Rayleigh time);
// but a case can also give gravity, or a speed, so large that a sphere
// moves a sizeable part of its radius in one step — then a shorter step is
// not the cure, the value is, and the message says which key it is.
#include <string>

#include "formats/case_file.hpp"

namespace winnow {

// What the cause needs of the case's spheres, taken while the case still
// holds them (a run releases them once the system has its own copy): the
// smallest radius the run will see and the fastest initial or prescribed
// speed, with where the case gives it.
struct CaseMotion {
  double smallest_radius = 0.0;
  double fastest = 0.0;  // m/s
  std::string fastest_where;
};
CaseMotion case_motion(const DemCase& c);

// Why a run of this case would go unstable, when the case can tell: the
// sentence naming [simulation] gravity, or the fastest speed and where it
// was given, when a sphere would move more than a tenth of the smallest
// radius in one step (gravity: from rest, |g| dt^2; a speed v: v dt). In a
// coupled run `gas_speed` is the fastest gas the CFD side sent (m/s), which
// drag pulls the spheres towards. Empty when none does.
std::string instability_cause(const DemCase& c, const CaseMotion& m, double gas_speed = 0.0);

// The advice that ends the error of an unstable run: the cause above, or,
// without one, the time step against the Rayleigh time and what to change.
std::string instability_advice(const DemCase& c, const CaseMotion& m, double gas_speed = 0.0);

}  // namespace winnow
