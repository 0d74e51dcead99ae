#pragma once
// Fluid force on one particle (He et al. 2020, Eqs. 5-6) and the drag laws
// behind it. Plain inline functions, callable from kernels on both back ends
// and from host code and tests. docs/coupling.md ("Drag laws") explains the
// choices; every correlation below names its source.
//
// Convention. u is the interstitial (physical) fluid velocity at the particle,
// v the particle velocity, eps the local void fraction, d the diameter, V_p
// = pi d^3 / 6. Every law returns the per-particle drag coefficient K [kg/s]:
//
//     F_d = K (u - v)                                   (paper Eq. 6 with K = beta V_p / (1 - eps))
//     F_f = -V_p grad P + F_d                           (paper Eq. 5)
//
// This is the paper's "model A" split: the fluid momentum equation carries
// -eps grad P (paper Eq. 2) and the source S_p is the sum of the F_d alone
// (Eqs. 7, 12). In steady uniform flow through a fixed bed the fluid balance
// is eps dP/dx = -beta u, i.e. -dP/dx = beta U / eps^2 with U = eps u the
// superficial velocity; Gidaspow's Ergun branch then gives Ergun's pressure
// drop exactly (tests/test_drag_law.cpp checks it).
//
// Nothing here divides by the slip speed or by (1 - eps): each K is written
// in a form that is finite at zero slip (the Stokes limit) and at eps = 1.
#include <cmath>

#include "core/hd.hpp"
#include "core/vec3.hpp"

namespace winnow {

namespace drag_detail {
constexpr double pi = 3.14159265358979323846;
}

// The drag laws, one row each: the name a case file spells (also the
// DragLawKind), its source, and the function below that gives K at a
// clipped void fraction, all with the signature
//   double f(const DragLaw&, double eps, double d, double rho_f, double mu_f, double slip_speed).
// Adding a law is one such function, with its citation beside it, and one
// row here: the enum, the names, the parser, drag_coefficient's dispatch,
// the case reader's list of choices and the tests that run over every law
// follow from the table (and DragLaw.TableIsWhatTheCaseFileReferenceLists
// holds docs/case-file.md to it). Rows keep their order: the enum's values
// are the rows' indices.
#define WINNOW_DRAG_LAWS(X)                                                                                   \
  X(gidaspow, "Gidaspow (1994): Ergun (1952) below the switch, Wen & Yu (1966) above", gidaspow_law)         \
  X(di_felice, "Di Felice (1994), with Dallavalle's (1948) single-sphere drag", di_felice_law)              \
  X(beetstra, "Beetstra, van der Hoef & Kuipers (2007)", beetstra_law)                                       \
  X(schiller_naumann, "Schiller & Naumann (1933), a single sphere: no void-fraction correction", schiller_naumann_law)

#define WINNOW_DRAG_LAW_KIND(name, source, function) name,
enum class DragLawKind : int { WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_KIND) };
#undef WINNOW_DRAG_LAW_KIND

#define WINNOW_DRAG_LAW_ONE(name, source, function) +1
constexpr int kDragLawCount = 0 WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_ONE);
#undef WINNOW_DRAG_LAW_ONE
// Every kind, in the order of the table (so kAllDragLaws[int(kind)] == kind).
#define WINNOW_DRAG_LAW_ENTRY(name, source, function) DragLawKind::name,
constexpr DragLawKind kAllDragLaws[kDragLawCount] = {WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_ENTRY)};
#undef WINNOW_DRAG_LAW_ENTRY
// Names as a case file spells them, and their sources, indexed like kAllDragLaws.
#define WINNOW_DRAG_LAW_NAME(name, source, function) #name,
constexpr const char* kDragLawNames[kDragLawCount] = {WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_NAME)};
#undef WINNOW_DRAG_LAW_NAME
#define WINNOW_DRAG_LAW_SOURCE(name, source, function) source,
constexpr const char* kDragLawSources[kDragLawCount] = {WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_SOURCE)};
#undef WINNOW_DRAG_LAW_SOURCE

struct DragLaw {
  DragLawKind kind = DragLawKind::gidaspow;
  // Gidaspow: Ergun for eps < switch, Wen-Yu for eps >= switch.
  double switch_void_fraction = 0.8;
  // Every law sees eps clipped to [min, max]. 0.3 lies below random close
  // packing (eps ~ 0.36) so no real packed bed is clipped, but catches the
  // spikes a sampling sphere gives when particles overlap or order locally
  // (Ergun's (1-eps)^2/eps^3 grows 2x from 0.36 to 0.3 and without bound
  // below). 1.0 because a lone particle has eps = 1, and every law is finite
  // there. See docs/coupling.md.
  double min_void_fraction = 0.3;
  double max_void_fraction = 1.0;
};

inline const char* drag_law_source(DragLawKind kind) {
  const int i = static_cast<int>(kind);
  return i >= 0 && i < kDragLawCount ? kDragLawSources[i] : "unknown";
}

inline const char* drag_law_name(DragLawKind kind) {
  const int i = static_cast<int>(kind);
  return i >= 0 && i < kDragLawCount ? kDragLawNames[i] : "unknown";
}

// Looks a name up in kDragLawNames; false (kind untouched) when unknown.
inline bool parse_drag_law(const char* name, DragLawKind& kind) {
  if (name == nullptr) return false;
  for (int i = 0; i < kDragLawCount; ++i) {
    const char* a = name;
    const char* b = kDragLawNames[i];
    while (*a != '\0' && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == '\0' && *b == '\0') {
      kind = kAllDragLaws[i];
      return true;
    }
  }
  return false;
}

// eps limited to the law's range. A NaN void fraction comes back as the
// lower bound (fmax ignores NaN), so a bad input cannot poison the force.
WINNOW_HD_INLINE double clipped_void_fraction(const DragLaw& law, double void_fraction) {
  return fmin(fmax(void_fraction, law.min_void_fraction), law.max_void_fraction);
}

// Schiller & Naumann (1933), Z. Ver. Dtsch. Ing. 77:318, with the usual
// Newton-regime cap: C_d Re / 24 = 1 + 0.15 Re^0.687 for Re < 1000, and
// C_d = 0.44 (so C_d Re / 24 = 0.44 Re / 24) from Re = 1000 on. This is the
// form Wen & Yu (1966) and Gidaspow (1994) use, and what OpenFOAM's
// SchillerNaumann / ErgunWenYu models implement. Finite at Re = 0.
WINNOW_HD_INLINE double schiller_naumann_factor(double reynolds) {
  return reynolds < 1000.0 ? 1.0 + 0.15 * pow(reynolds, 0.687) : 0.44 * reynolds / 24.0;
}

WINNOW_HD_INLINE double particle_volume(double diameter) {
  return drag_detail::pi / 6.0 * diameter * diameter * diameter;
}

// Stokes drag coefficient of an isolated sphere, 3 pi mu d [kg/s].
WINNOW_HD_INLINE double stokes_coefficient(double diameter, double fluid_viscosity) {
  return 3.0 * drag_detail::pi * fluid_viscosity * diameter;
}

// ---------------------------------------------------------------------------
// Gidaspow (1994), "Multiphase Flow and Fluidization", Academic Press,
// combining Ergun (1952), Chem. Eng. Prog. 48:89, and Wen & Yu (1966), Chem.
// Eng. Prog. Symp. Ser. 62:100 (the model of He et al. 2020, section 2.1):
//   eps <  eps_s: beta = 150 (1-eps)^2 mu / (eps d^2) + 1.75 (1-eps) rho |u-v| / d
//   eps >= eps_s: beta = 3/4 C_d eps (1-eps) rho |u-v| / d * eps^-2.65,
//                 C_d = 24/Re (1 + 0.15 Re^0.687) (Re < 1000), 0.44 above,
// Re = eps rho d |u-v| / mu. The per-particle coefficient K = beta V_p/(1-eps)
// is formed with (1-eps) cancelled by hand:
//   Ergun:  K = V_p [150 (1-eps) mu / (eps d^2) + 1.75 rho |u-v| / d]
//   Wen-Yu: K = 3 pi mu d eps^-2.65 (C_d Re / 24)
// so it stays finite at eps = 1 (where beta itself is 0) and at zero slip.
WINNOW_HD_INLINE double gidaspow_coefficient_unclipped(double eps, double switch_void_fraction, double diameter,
                                                       double fluid_density, double fluid_viscosity,
                                                       double slip_speed) {
  const double s = fabs(slip_speed);
  if (eps < switch_void_fraction) {
    const double volume = particle_volume(diameter);
    return volume * (150.0 * (1.0 - eps) * fluid_viscosity / (eps * diameter * diameter) +
                     1.75 * fluid_density * s / diameter);
  }
  const double reynolds = eps * fluid_density * diameter * s / fluid_viscosity;
  return stokes_coefficient(diameter, fluid_viscosity) * pow(eps, -2.65) * schiller_naumann_factor(reynolds);
}

// beta [kg/(m^3 s)] itself, at the clipped void fraction and the law's switch
// (for tests and for a CFD side that wants the volumetric coefficient).
WINNOW_HD_INLINE double gidaspow_beta(const DragLaw& law, double void_fraction, double diameter,
                                      double fluid_density, double fluid_viscosity, double slip_speed) {
  const double eps = clipped_void_fraction(law, void_fraction);
  const double volume = particle_volume(diameter);
  return gidaspow_coefficient_unclipped(eps, law.switch_void_fraction, diameter, fluid_density, fluid_viscosity,
                                        slip_speed) *
         (1.0 - eps) / volume;
}

// ---------------------------------------------------------------------------
// Di Felice (1994), Int. J. Multiphase Flow 20:153-159:
//   F_d = 1/8 C_d rho pi d^2 eps^(2-chi) |u-v| (u-v),
//   C_d = (0.63 + 4.8/sqrt(Re))^2           (Dallavalle 1948),
//   chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),
//   Re  = eps rho d |u-v| / mu               (superficial slip eps |u-v|).
// C_d |u-v| = (0.63 sqrt|u-v| + 4.8 sqrt(mu / (eps rho d)))^2 has no 1/|u-v|,
// so K is finite at zero slip; there chi -> 3.7 (its Re -> 0 limit).
// At eps = 1 this is exactly Dallavalle's single-sphere drag.
WINNOW_HD_INLINE double di_felice_coefficient_unclipped(double eps, double diameter, double fluid_density,
                                                        double fluid_viscosity, double slip_speed) {
  const double s = fabs(slip_speed);
  const double reynolds = eps * fluid_density * diameter * s / fluid_viscosity;
  double chi = 3.7;
  if (reynolds > 0.0) {
    const double t = 1.5 - log10(reynolds);
    chi = 3.7 - 0.65 * exp(-0.5 * t * t);
  }
  const double root = 0.63 * sqrt(s) + 4.8 * sqrt(fluid_viscosity / (eps * fluid_density * diameter));
  return 0.125 * drag_detail::pi * fluid_density * diameter * diameter * pow(eps, 2.0 - chi) * root * root;
}

// ---------------------------------------------------------------------------
// Beetstra, van der Hoef & Kuipers (2007), "Drag force of intermediate
// Reynolds number flow past mono- and bidisperse arrays of spheres", AIChE J.
// 53:489-501 (lattice-Boltzmann fit, monodisperse form; the low-Re part is
// van der Hoef, Beetstra & Kuipers 2005, J. Fluid Mech. 528:233), phi = 1 - eps:
//   F(phi, Re) = 10 phi / eps^2 + eps^2 (1 + 1.5 sqrt(phi))
//              + 0.413 Re / (24 eps^2) * (1/eps + 3 eps phi + 8.4 Re^-0.343)
//                                      / (1 + 10^(3 phi) Re^-(1+4 phi)/2),
// with Re = eps rho d |u-v| / mu built on the SUPERFICIAL slip eps |u-v|, and
// F normalised by the Stokes drag at that superficial slip: F_d = 3 pi mu d
// (eps |u-v|) F, i.e. K = 3 pi mu d eps F. This is the drag of model A (the
// fluid force minus the -V_p grad P part): its low-Re dense limit
// 10 phi / eps^2 reproduces Carman-Kozeny's 180 phi^2 mu U / (eps^3 d^2)
// under the balance eps grad P = -n F_d, and F -> 1 as phi, Re -> 0.
// Cross-checked against OpenFOAM's dragModels::Beetstra (CdRe = 24 eps F
// with Re_s = eps Re, i.e. K = 3 pi mu d eps F per particle).
// The last term is evaluated with Re^((1+4phi)/2) multiplied through,
//   Re X / Y = (Re/eps + 3 eps phi Re + 8.4 Re^0.657) Re^a / (Re^a + 10^(3 phi)),
// a = (1+4 phi)/2, which is exactly 0 at Re = 0 instead of inf/inf.
WINNOW_HD_INLINE double beetstra_F(double eps, double reynolds) {
  const double phi = 1.0 - eps;
  const double eps2 = eps * eps;
  const double low = 10.0 * phi / eps2 + eps2 * (1.0 + 1.5 * sqrt(phi));
  const double a = 0.5 * (1.0 + 4.0 * phi);
  const double re_a = pow(reynolds, a);
  const double numerator = reynolds / eps + 3.0 * eps * phi * reynolds + 8.4 * pow(reynolds, 0.657);
  const double inertial = 0.413 / (24.0 * eps2) * numerator * re_a / (re_a + pow(10.0, 3.0 * phi));
  return low + inertial;
}

WINNOW_HD_INLINE double beetstra_coefficient_unclipped(double eps, double diameter, double fluid_density,
                                                       double fluid_viscosity, double slip_speed) {
  const double reynolds = eps * fluid_density * diameter * fabs(slip_speed) / fluid_viscosity;
  return stokes_coefficient(diameter, fluid_viscosity) * eps * beetstra_F(eps, reynolds);
}

// ---------------------------------------------------------------------------
// Schiller & Naumann (1933) for an isolated sphere: F_d = 3 pi mu d
// (1 + 0.15 Re^0.687)(u - v) for Re < 1000, 1/8 C_d rho pi d^2 |u-v|(u-v)
// with C_d = 0.44 above; Re = rho d |u-v| / mu. The void fraction is ignored.
WINNOW_HD_INLINE double schiller_naumann_coefficient(double diameter, double fluid_density, double fluid_viscosity,
                                                     double slip_speed) {
  const double reynolds = fluid_density * diameter * fabs(slip_speed) / fluid_viscosity;
  return stokes_coefficient(diameter, fluid_viscosity) * schiller_naumann_factor(reynolds);
}

// ---------------------------------------------------------------------------
// The table's functions: every law with the one signature (eps already
// clipped); each forwards to its formula above.
WINNOW_HD_INLINE double gidaspow_law(const DragLaw& law, double eps, double diameter, double fluid_density,
                                     double fluid_viscosity, double slip_speed) {
  return gidaspow_coefficient_unclipped(eps, law.switch_void_fraction, diameter, fluid_density, fluid_viscosity,
                                        slip_speed);
}
WINNOW_HD_INLINE double di_felice_law(const DragLaw&, double eps, double diameter, double fluid_density,
                                      double fluid_viscosity, double slip_speed) {
  return di_felice_coefficient_unclipped(eps, diameter, fluid_density, fluid_viscosity, slip_speed);
}
WINNOW_HD_INLINE double beetstra_law(const DragLaw&, double eps, double diameter, double fluid_density,
                                     double fluid_viscosity, double slip_speed) {
  return beetstra_coefficient_unclipped(eps, diameter, fluid_density, fluid_viscosity, slip_speed);
}
WINNOW_HD_INLINE double schiller_naumann_law(const DragLaw&, double, double diameter, double fluid_density,
                                             double fluid_viscosity, double slip_speed) {
  return schiller_naumann_coefficient(diameter, fluid_density, fluid_viscosity, slip_speed);
}

// The one entry point: K [kg/s] with F_d = K (u - v). slip_speed = |u - v|
// (its sign is ignored); void_fraction is clipped to the law's range first.
// The switch is the table's (WINNOW_DRAG_LAWS), one case a row; the law is
// the same for every particle of a run, so the branch is predicted.
WINNOW_HD_INLINE double drag_coefficient(const DragLaw& law, double void_fraction, double diameter,
                                         double fluid_density, double fluid_viscosity, double slip_speed) {
  const double eps = clipped_void_fraction(law, void_fraction);
  switch (law.kind) {
#define WINNOW_DRAG_LAW_CASE(name, source, function) \
  case DragLawKind::name:                            \
    return function(law, eps, diameter, fluid_density, fluid_viscosity, slip_speed);
    WINNOW_DRAG_LAWS(WINNOW_DRAG_LAW_CASE)
#undef WINNOW_DRAG_LAW_CASE
  }
  return 0.0;
}

// F_d = K (u - v) (paper Eq. 6), u interstitial fluid velocity at the particle.
WINNOW_HD_INLINE Vec3 drag_force(const DragLaw& law, double void_fraction, double diameter, double fluid_density,
                                 double fluid_viscosity, Vec3 fluid_velocity, Vec3 particle_velocity) {
  const Vec3 slip = fluid_velocity - particle_velocity;
  return drag_coefficient(law, void_fraction, diameter, fluid_density, fluid_viscosity, norm(slip)) * slip;
}

// F_f = -V_p grad P + F_d (paper Eq. 5).
WINNOW_HD_INLINE Vec3 fluid_force(const DragLaw& law, double void_fraction, double diameter, double fluid_density,
                                  double fluid_viscosity, Vec3 fluid_velocity, Vec3 particle_velocity,
                                  Vec3 pressure_gradient) {
  const double volume = particle_volume(diameter);
  return drag_force(law, void_fraction, diameter, fluid_density, fluid_viscosity, fluid_velocity,
                    particle_velocity) -
         volume * pressure_gradient;
}

}  // namespace winnow
