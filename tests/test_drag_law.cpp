// Drag laws (src/coupling/drag_law.hpp) against hand-computed values, the
// analytic limits, and the fluid-particle facts of docs/verification-references.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <string>

#include "coupling/drag_law.hpp"

using namespace winnow;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double g = 9.81;

// The air case: d 1.2 mm, rho 1.2 kg/m^3, mu 1.8e-5 Pa s, |u-v| 1 m/s.
constexpr double air_d = 1.2e-3, air_rho = 1.2, air_mu = 1.8e-5, air_slip = 1.0;

DragLaw law_of(DragLawKind kind) {
  DragLaw law;
  law.kind = kind;
  return law;
}

double volume_of(double d) { return pi / 6.0 * d * d * d; }

// Slip speed at which drag balances weight minus buoyancy, by bisection.
double terminal_velocity(const DragLaw& law, double eps, double d, double rho_p, double rho_f, double mu) {
  const double net_weight = volume_of(d) * (rho_p - rho_f) * g;
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (drag_coefficient(law, eps, d, rho_f, mu, mid) * mid < net_weight) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(DragLaw, NamesRoundTripThroughTheParser) {
  for (int i = 0; i < kDragLawCount; ++i) {
    DragLawKind kind = DragLawKind::schiller_naumann;
    ASSERT_TRUE(parse_drag_law(kDragLawNames[i], kind)) << kDragLawNames[i];
    EXPECT_EQ(kind, kAllDragLaws[i]);
    EXPECT_EQ(static_cast<int>(kind), i);
    EXPECT_STREQ(drag_law_name(kind), kDragLawNames[i]);
  }
  EXPECT_STREQ(drag_law_name(DragLawKind::gidaspow), "gidaspow");
  EXPECT_STREQ(drag_law_name(DragLawKind::di_felice), "di_felice");
  EXPECT_STREQ(drag_law_name(DragLawKind::beetstra), "beetstra");
  EXPECT_STREQ(drag_law_name(DragLawKind::schiller_naumann), "schiller_naumann");
  DragLawKind kind = DragLawKind::beetstra;
  EXPECT_FALSE(parse_drag_law("gidaspo", kind));
  EXPECT_FALSE(parse_drag_law("gidaspow2", kind));
  EXPECT_FALSE(parse_drag_law("", kind));
  EXPECT_FALSE(parse_drag_law(nullptr, kind));
  EXPECT_EQ(kind, DragLawKind::beetstra);
}

// Air case by hand.
// eps = 0.45 (Ergun): 150 (0.55^2)(1.8e-5) / (0.45 * 1.44e-6) = 1260.417
//                     1.75 (0.55)(1.2)(1) / 1.2e-3             =  962.500
//                     beta                                      = 2222.917 kg/(m^3 s)
// eps = 0.9 (Wen-Yu): Re = 0.9 * 1.2 * 1.2e-3 * 1 / 1.8e-5 = 72, 72^0.687 = 18.879,
//                     C_d = 24/72 (1 + 0.15 * 18.879) = 1.27730, 0.9^-2.65 = 1.32208,
//                     beta = 0.75 * 1.27730 * 0.9 * 0.1 * 1.2 / 1.2e-3 * 1.32208 = 113.987
// The case-file reference lists exactly the table's laws (and each has its
// source), so a law added to the table cannot go undocumented.
TEST(DragLaw, TableIsWhatTheCaseFileReferenceLists) {
  std::ifstream doc(std::string(WINNOW_SOURCE_DIR) + "/docs/case-file.md");
  ASSERT_TRUE(doc.good());
  std::string line, row;
  while (std::getline(doc, line))
    if (line.rfind("| `drag_law` |", 0) == 0) row = line;
  ASSERT_FALSE(row.empty()) << "docs/case-file.md has no `drag_law` row";
  const std::size_t from = row.find('|', 2), to = row.find('|', from + 1);  // the second column: the choices
  const std::string choices = row.substr(from, to - from);
  std::set<std::string> listed;
  for (std::size_t at = choices.find('"'); at != std::string::npos; at = choices.find('"', at + 1)) {
    const std::size_t end = choices.find('"', at + 1);
    listed.insert(choices.substr(at + 1, end - at - 1));
    at = end;
  }
  std::set<std::string> table;
  for (int i = 0; i < kDragLawCount; ++i) {
    table.insert(kDragLawNames[i]);
    EXPECT_GT(std::strlen(drag_law_source(kAllDragLaws[i])), 10u) << kDragLawNames[i] << " has no source";
  }
  EXPECT_EQ(listed, table) << row;
}

TEST(DragLaw, GidaspowBetaMatchesHandValues) {
  const DragLaw law = law_of(DragLawKind::gidaspow);
  const double dense = gidaspow_beta(law, 0.45, air_d, air_rho, air_mu, air_slip);
  const double dilute = gidaspow_beta(law, 0.9, air_d, air_rho, air_mu, air_slip);
  std::printf("Gidaspow beta: eps 0.45 -> %.4f, eps 0.9 -> %.4f kg/(m^3 s)\n", dense, dilute);
  EXPECT_NEAR(dense, 2222.917, 1e-3 * 2222.917);
  EXPECT_NEAR(dilute, 113.987, 1e-3 * 113.987);
}

// Ergun at 0.8 - 1e-9: 150 (0.04)(1.8e-5)/(0.8 * 1.44e-6) + 1.75 (0.2)(1.2)/1.2e-3
//                      = 93.75 + 350 = 443.75
// Wen-Yu at 0.8: Re = 64, C_d = 24/64 (1 + 0.15 * 64^0.687) = 1.35443,
//                beta = 0.75 C_d 0.8 * 0.2 * 1000 * 0.8^-2.65 = 293.59
// At 0.7 (switch moved there): Ergun 766.07, Wen-Yu 587.59.
TEST(DragLaw, GidaspowJumpsAtTheSwitchAndTheSwitchIsAParameter) {
  const double below = std::nextafter(0.8, 0.0), tiny = 1e-9;
  DragLaw law = law_of(DragLawKind::gidaspow);
  EXPECT_DOUBLE_EQ(law.switch_void_fraction, 0.8);
  const double ergun = gidaspow_beta(law, below, air_d, air_rho, air_mu, air_slip);
  const double wen_yu = gidaspow_beta(law, 0.8, air_d, air_rho, air_mu, air_slip);
  std::printf("Gidaspow at the 0.8 switch: Ergun %.3f, Wen-Yu %.3f\n", ergun, wen_yu);
  EXPECT_NEAR(ergun, 443.75, 1e-6 * 443.75);
  EXPECT_NEAR(wen_yu, 293.59, 1e-4 * 293.59);
  // With the default switch, 0.7 is inside the Ergun branch: no jump there.
  const double at_07_lo = gidaspow_beta(law, 0.7 - tiny, air_d, air_rho, air_mu, air_slip);
  const double at_07_hi = gidaspow_beta(law, 0.7 + tiny, air_d, air_rho, air_mu, air_slip);
  EXPECT_NEAR(at_07_lo, at_07_hi, 1e-6 * at_07_lo);
  EXPECT_NEAR(at_07_lo, 766.07, 1e-4 * 766.07);

  law.switch_void_fraction = 0.7;
  const double moved_lo = gidaspow_beta(law, 0.7 - tiny, air_d, air_rho, air_mu, air_slip);
  const double moved_hi = gidaspow_beta(law, 0.7, air_d, air_rho, air_mu, air_slip);
  std::printf("Gidaspow at a 0.7 switch: Ergun %.3f, Wen-Yu %.3f\n", moved_lo, moved_hi);
  EXPECT_NEAR(moved_lo, 766.07, 1e-4 * 766.07);
  EXPECT_NEAR(moved_hi, 587.59, 1e-4 * 587.59);
  // ... and 0.8 is now inside the Wen-Yu branch: continuous there.
  const double at_08_lo = gidaspow_beta(law, 0.8 - tiny, air_d, air_rho, air_mu, air_slip);
  const double at_08_hi = gidaspow_beta(law, 0.8, air_d, air_rho, air_mu, air_slip);
  EXPECT_NEAR(at_08_lo, at_08_hi, 1e-6 * at_08_hi);
  EXPECT_NEAR(at_08_hi, wen_yu, 1e-12 * wen_yu);
}

// K = beta V_p / (1 - eps) (paper Eq. 6) wherever (1 - eps) > 0; at eps = 1
// beta is 0 but K is the single-sphere (Schiller-Naumann) drag.
TEST(DragLaw, GidaspowCoefficientIsBetaVolumeOverSolidFraction) {
  const DragLaw law = law_of(DragLawKind::gidaspow);
  const double vp = volume_of(air_d);
  for (double eps : {0.3, 0.45, 0.6, 0.79, 0.8, 0.9, 0.99}) {
    for (double slip : {0.0, 1e-3, 1.0, 20.0, 400.0}) {  // 400 m/s: Re > 1000 at eps >= 0.8
      const double beta = gidaspow_beta(law, eps, air_d, air_rho, air_mu, slip);
      const double k = drag_coefficient(law, eps, air_d, air_rho, air_mu, slip);
      EXPECT_NEAR(k, beta * vp / (1.0 - eps), 1e-12 * k) << eps << " " << slip;
    }
  }
  EXPECT_EQ(gidaspow_beta(law, 1.0, air_d, air_rho, air_mu, air_slip), 0.0);
  const double k1 = drag_coefficient(law, 1.0, air_d, air_rho, air_mu, air_slip);
  const double sn = drag_coefficient(law_of(DragLawKind::schiller_naumann), 1.0, air_d, air_rho, air_mu, air_slip);
  EXPECT_NEAR(k1, sn, 1e-14 * sn);
  // Newton regime of Wen-Yu (Re = 0.9 * 1.2 * 1.2e-3 * 400 / 1.8e-5 = 28800):
  // beta = 0.75 * 0.44 * 0.9 * 0.1 * 1.2 * 400 / 1.2e-3 * 0.9^-2.65 = 15706.6
  const double newton = gidaspow_beta(law, 0.9, air_d, air_rho, air_mu, 400.0);
  EXPECT_NEAR(newton, 0.75 * 0.44 * 0.9 * 0.1 * 1.2 * 400.0 / 1.2e-3 * std::pow(0.9, -2.65), 1e-12 * newton);
}

// Packed bed (docs/verification-references.md): d 1 mm, rho_f 10, mu 1.5e-3, eps 0.451335,
// L 15.6 mm. The paper's fluid equation is model A (Eq. 2: -eps grad P ...
// - S_p, S_p from Eq. 7). A fixed bed (v = 0) in steady uniform flow with
// superficial velocity U, interstitial u = U / eps, n = (1 - eps)/V_p
// particles per bed volume: 0 = -eps dP/dx - n K u, so
//     dP/L = n K u / eps = beta U / eps^2,
// which for the Ergun branch is Ergun's equation term by term. The particles
// carry the whole drop: n (V_p dP/L + K u) = dP/L.
// A consistency test (hence its name): Gidaspow's dense branch *is*
// Ergun's equation written as beta, so this checks the algebra of the
// per-particle coefficient K = beta V_p / (1 - eps) and of the force split,
// not a law against an independent reference. Those are the single-sphere
// limits below (Stokes, Schiller-Naumann, Dallavalle) and, for a bed,
// Fluidization.MinimumFluidizationVelocityMatchesWenYu's correlation.
TEST(DragLaw, ConsistencyGidaspowDenseBranchIsErgunsPressureDrop) {
  const double d = 1e-3, rho = 10.0, mu = 1.5e-3, eps = 0.451335, length = 15.6e-3;
  const DragLaw law = law_of(DragLawKind::gidaspow);
  const double vp = volume_of(d), n = (1.0 - eps) / vp;
  const double us[] = {0.002, 0.005, 0.01, 0.02};
  const double listed[] = {23.0, 57.5, 115.1, 230.5};
  for (int i = 0; i < 4; ++i) {
    const double U = us[i], u = U / eps;
    const double k = drag_coefficient(law, eps, d, rho, mu, u);
    const double gradient = n * k * u / eps;  // -dP/dx
    const double drop = gradient * length;
    const double ergun = length * (150.0 * (1.0 - eps) * (1.0 - eps) * mu * U / (eps * eps * eps * d * d) +
                                   1.75 * (1.0 - eps) * rho * U * U / (eps * eps * eps * d));
    std::printf("packed bed U %.3f m/s: dP %.3f Pa (Ergun %.3f, listed %.1f)\n", U, drop, ergun, listed[i]);
    EXPECT_NEAR(drop, ergun, 1e-12 * ergun);
    EXPECT_NEAR(drop, listed[i], 5e-3 * listed[i]);
    // Pressure-gradient force plus drag on the particles of a unit bed volume.
    EXPECT_NEAR(n * (vp * gradient + k * u), gradient, 1e-12 * gradient);
  }
}

// Di Felice at eps = 1 is Dallavalle's single sphere:
// F = pi/8 (0.63 + 4.8/sqrt(Re))^2 rho d^2 |u-v|^2, Re = rho d |u-v| / mu.
TEST(DragLaw, DiFeliceAtUnitVoidFractionIsDallavalle) {
  const DragLaw law = law_of(DragLawKind::di_felice);
  for (double slip : {1e-4, 0.01, 1.0, 30.0}) {
    const double re = air_rho * air_d * slip / air_mu;
    const double cd = (0.63 + 4.8 / std::sqrt(re)) * (0.63 + 4.8 / std::sqrt(re));
    const double force = pi / 8.0 * cd * air_rho * air_d * air_d * slip * slip;
    const double k = drag_coefficient(law, 1.0, air_d, air_rho, air_mu, slip);
    EXPECT_NEAR(k * slip, force, 1e-12 * force) << slip;
  }
  // Below eps = 1, against the formula written out: eps = 0.6, slip 1 m/s,
  // Re = 0.6 * 1.2 * 1.2e-3 * 1 / 1.8e-5 = 48.
  const double eps = 0.6, re = eps * air_rho * air_d * air_slip / air_mu;
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * (1.5 - std::log10(re)) * (1.5 - std::log10(re)));
  const double cd = (0.63 + 4.8 / std::sqrt(re)) * (0.63 + 4.8 / std::sqrt(re));
  const double force = 0.125 * cd * air_rho * pi * air_d * air_d * std::pow(eps, 2.0 - chi) * air_slip * air_slip;
  EXPECT_NEAR(drag_coefficient(law, eps, air_d, air_rho, air_mu, air_slip) * air_slip, force, 1e-12 * force);
}

TEST(DragLaw, SchillerNaumannTendsToStokes) {
  const DragLaw law = law_of(DragLawKind::schiller_naumann);
  const double stokes = 3.0 * pi * air_mu * air_d;
  for (double slip : {0.0, 1e-300, 1e-30, 1e-20}) {
    EXPECT_NEAR(drag_coefficient(law, 1.0, air_d, air_rho, air_mu, slip), stokes, 1e-12 * stokes) << slip;
  }
  // Re = 1.2 * 1.2e-3 * 1 / 1.8e-5 = 80 (no eps here):
  // 3 pi mu d (1 + 0.15 * 80^0.687) = 3 pi mu d * 4.04449.
  const double k80 = drag_coefficient(law, 1.0, air_d, air_rho, air_mu, air_slip);
  EXPECT_NEAR(k80, stokes * (1.0 + 0.15 * std::pow(80.0, 0.687)), 1e-12 * k80);
  EXPECT_NEAR(k80 / stokes, 4.04449, 1e-5 * 4.04449);
  // Newton regime, Re = 1.2 * 1.2e-3 * 20 / 1.8e-5 = 1600: F = pi/8 0.44 rho d^2 |u-v|^2.
  const double newton = pi / 8.0 * 0.44 * air_rho * air_d * air_d * 20.0;
  EXPECT_NEAR(drag_coefficient(law, 1.0, air_d, air_rho, air_mu, 20.0), newton, 1e-12 * newton);
  // The void fraction plays no part.
  EXPECT_EQ(drag_coefficient(law, 0.4, air_d, air_rho, air_mu, air_slip),
            drag_coefficient(law, 1.0, air_d, air_rho, air_mu, air_slip));
}

// docs/verification-references.md: d 100 um, rho_p 3000, rho_f 10, mu 1e-4, buoyancy included.
// Schiller-Naumann 0.1373 m/s, Dallavalle / Di Felice at eps = 1 0.1286 m/s.
// Gidaspow at eps = 1 is Wen-Yu with eps^-2.65 = 1, i.e. Schiller-Naumann.
// Beetstra's eps -> 1 limit is its own single-sphere fit,
// F = 1 + 0.413 Re/24 (1 + 8.4 Re^-0.343)/(1 + Re^-1/2), slightly below
// Schiller-Naumann near Re 1.4; an independent bisection of that formula
// (Python, double precision) gives v_t = 0.14612 m/s.
TEST(DragLaw, TerminalVelocityOfASingleSphere) {
  const double d = 100e-6, rho_p = 3000.0, rho_f = 10.0, mu = 1e-4;
  const double sn = terminal_velocity(law_of(DragLawKind::schiller_naumann), 1.0, d, rho_p, rho_f, mu);
  const double df = terminal_velocity(law_of(DragLawKind::di_felice), 1.0, d, rho_p, rho_f, mu);
  const double gi = terminal_velocity(law_of(DragLawKind::gidaspow), 1.0, d, rho_p, rho_f, mu);
  const double be = terminal_velocity(law_of(DragLawKind::beetstra), 1.0, d, rho_p, rho_f, mu);
  std::printf("terminal velocity: Schiller-Naumann %.5f (Re %.3f), Di Felice %.5f, Gidaspow %.5f, "
              "Beetstra %.5f m/s\n",
              sn, rho_f * d * sn / mu, df, gi, be);
  EXPECT_NEAR(sn, 0.1373, 0.01 * 0.1373);
  EXPECT_NEAR(df, 0.1286, 0.01 * 0.1286);
  EXPECT_NEAR(gi, sn, 1e-12 * sn);
  EXPECT_NEAR(be, 0.14612, 1e-4 * 0.14612);
  // The Stokes estimate (rho_p - rho_f) g d^2 / (18 mu) = 0.16295 bounds them all.
  const double stokes = (rho_p - rho_f) * g * d * d / (18.0 * mu);
  EXPECT_LT(sn, stokes);
  EXPECT_LT(df, stokes);
  EXPECT_LT(be, stokes);
}

// F(phi = 0.4, Re = 100) by hand (Re superficial):
//   10 phi / eps^2                          = 11.111111
//   eps^2 (1 + 1.5 sqrt(phi))               =  0.701526
//   0.413 Re / (24 eps^2)                   =  4.780093
//   1/eps + 3 eps phi + 8.4 Re^-0.343       =  4.117596
//   1 + 10^(3 phi) Re^-(1 + 4 phi)/2        =  1.039811
//   F = 11.111111 + 0.701526 + 4.780093 * 4.117596 / 1.039811 = 30.74155
// K = 3 pi mu d eps F, the slip chosen so that eps rho d |u-v| / mu = 100.
TEST(DragLaw, BeetstraMatchesHandValue) {
  const double f = beetstra_F(0.6, 100.0);
  std::printf("Beetstra F(phi 0.4, Re 100) = %.6f\n", f);
  EXPECT_NEAR(f, 30.74155, 1e-6 * 30.74155);
  const double eps = 0.6, slip = 100.0 * air_mu / (eps * air_rho * air_d);
  const double k = drag_coefficient(law_of(DragLawKind::beetstra), eps, air_d, air_rho, air_mu, slip);
  EXPECT_NEAR(k, 3.0 * pi * air_mu * air_d * eps * f, 1e-12 * k);
}

TEST(DragLaw, BeetstraLimits) {
  const DragLaw law = law_of(DragLawKind::beetstra);
  const double stokes = 3.0 * pi * air_mu * air_d;
  // eps -> 1, Re -> 0: Stokes.
  for (double slip : {0.0, 1e-300, 1e-20}) {
    EXPECT_NEAR(drag_coefficient(law, 1.0, air_d, air_rho, air_mu, slip), stokes, 1e-12 * stokes) << slip;
  }
  // Approached as sqrt(phi): K / (3 pi mu d) = eps F0 = 10 phi/eps + eps^3 (1 + 1.5 sqrt(phi)).
  const double near_one = 1.0 - 1e-13, phi_small = 1.0 - near_one;
  const double k_near = drag_coefficient(law, near_one, air_d, air_rho, air_mu, 0.0);
  EXPECT_NEAR(k_near / stokes,
              10.0 * phi_small / near_one + near_one * near_one * near_one * (1.0 + 1.5 * std::sqrt(phi_small)),
              1e-14);
  EXPECT_LT(k_near / stokes - 1.0, 2.0 * std::sqrt(phi_small));
  // Re -> 0 in a dense bed: van der Hoef et al. (2005),
  // F0 = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi)) = 20.515165 at phi = 0.5.
  EXPECT_NEAR(beetstra_F(0.5, 0.0), 20.0 + 0.25 * (1.0 + 1.5 * std::sqrt(0.5)), 1e-12 * 20.5);
  EXPECT_NEAR(beetstra_F(0.5, 0.0), 20.515165, 1e-7 * 20.5);
  // ... whose leading term is Carman-Kozeny under the model-A balance:
  // -dP/dx = n K u / eps = 180 phi^2 mu U / (eps^3 d^2) + the eps^2(...) rest.
  const double eps = 0.4, d = 1e-3, mu = 1.5e-3, rho = 10.0, U = 1e-6, u = U / eps;
  const double n = (1.0 - eps) / volume_of(d);
  const double gradient = n * drag_coefficient(law, eps, d, rho, mu, u) * u / eps;
  const double phi = 1.0 - eps;
  const double carman = 180.0 * phi * phi * mu * U / (eps * eps * eps * d * d);
  const double rest = carman * eps * eps * (1.0 + 1.5 * std::sqrt(phi)) / (10.0 * phi / (eps * eps));
  EXPECT_NEAR(gradient, carman + rest, 1e-4 * gradient);  // Re_s = 6.7e-6: the inertial term is far below 1e-4
}

// Default range [0.3, 1]; a void fraction outside it is clipped, for every law.
TEST(DragLaw, VoidFractionIsClippedToTheDocumentedRange) {
  const DragLaw defaults;
  EXPECT_EQ(defaults.kind, DragLawKind::gidaspow);
  EXPECT_DOUBLE_EQ(defaults.min_void_fraction, 0.3);
  EXPECT_DOUBLE_EQ(defaults.max_void_fraction, 1.0);
  EXPECT_DOUBLE_EQ(clipped_void_fraction(defaults, 0.1), 0.3);
  EXPECT_DOUBLE_EQ(clipped_void_fraction(defaults, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(clipped_void_fraction(defaults, 1.3), 1.0);
  EXPECT_DOUBLE_EQ(clipped_void_fraction(defaults, std::numeric_limits<double>::quiet_NaN()), 0.3);
  for (DragLawKind kind : kAllDragLaws) {
    const DragLaw law = law_of(kind);
    const auto k = [&](double eps) { return drag_coefficient(law, eps, air_d, air_rho, air_mu, air_slip); };
    EXPECT_EQ(k(0.0), k(0.3)) << drag_law_name(kind);
    EXPECT_EQ(k(0.2), k(0.3)) << drag_law_name(kind);
    EXPECT_EQ(k(1.5), k(1.0)) << drag_law_name(kind);
    EXPECT_EQ(k(-1.0), k(0.3)) << drag_law_name(kind);
    if (kind != DragLawKind::schiller_naumann) {
      EXPECT_NE(k(0.31), k(0.3)) << drag_law_name(kind);  // inside the range it matters
    }
  }
  // A narrower range is honoured, and gidaspow_beta clips the same way.
  DragLaw narrow = law_of(DragLawKind::gidaspow);
  narrow.min_void_fraction = 0.4;
  narrow.max_void_fraction = 0.95;
  EXPECT_EQ(drag_coefficient(narrow, 0.35, air_d, air_rho, air_mu, air_slip),
            drag_coefficient(narrow, 0.4, air_d, air_rho, air_mu, air_slip));
  EXPECT_EQ(drag_coefficient(narrow, 1.0, air_d, air_rho, air_mu, air_slip),
            drag_coefficient(narrow, 0.95, air_d, air_rho, air_mu, air_slip));
  EXPECT_EQ(gidaspow_beta(narrow, 0.2, air_d, air_rho, air_mu, air_slip),
            gidaspow_beta(narrow, 0.4, air_d, air_rho, air_mu, air_slip));
}

// Finite, positive K for every law over eps (inside and outside the range,
// including 1 and NaN) and slip (including 0 and the denormal range).
TEST(DragLaw, NeverNaNOrInfinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (DragLawKind kind : kAllDragLaws) {
    for (double eps : {-1.0, 0.0, 0.3, 0.45, 0.8, 0.95, 1.0, 2.0, nan}) {
      for (double slip : {0.0, 5e-324, 1e-300, 1e-12, 1.0, -1.0, 1e3, 1e8}) {
        DragLaw law = law_of(kind);
        const double k = drag_coefficient(law, eps, air_d, air_rho, air_mu, slip);
        EXPECT_TRUE(std::isfinite(k) && k > 0.0) << drag_law_name(kind) << " eps " << eps << " slip " << slip;
        if (kind == DragLawKind::gidaspow) {
          const double beta = gidaspow_beta(law, eps, air_d, air_rho, air_mu, slip);
          EXPECT_TRUE(std::isfinite(beta) && beta >= 0.0) << "eps " << eps << " slip " << slip;
        }
      }
    }
  }
}

// F_d = K (u - v) and F_f = -V_p grad P + F_d (paper Eqs. 5-6).
TEST(DragLaw, ForceVectorsFollowEquationsFiveAndSix) {
  const DragLaw law = law_of(DragLawKind::di_felice);
  const Vec3 u{0.3, -0.4, 1.2}, v{-0.3, 0.4, 0.0};  // slip (0.6, -0.8, 1.2), |slip| = sqrt(2.44)
  const double k = drag_coefficient(law, 0.7, air_d, air_rho, air_mu, std::sqrt(2.44));
  const Vec3 fd = drag_force(law, 0.7, air_d, air_rho, air_mu, u, v);
  EXPECT_NEAR(fd.x, 0.6 * k, 1e-15 * k);
  EXPECT_NEAR(fd.y, -0.8 * k, 1e-15 * k);
  EXPECT_NEAR(fd.z, 1.2 * k, 1e-15 * k);
  const Vec3 grad_p{0.0, 0.0, -1e4};
  const Vec3 ff = fluid_force(law, 0.7, air_d, air_rho, air_mu, u, v, grad_p);
  EXPECT_NEAR(ff.z, fd.z + volume_of(air_d) * 1e4, 1e-15 * ff.z);
  EXPECT_EQ(ff.x, fd.x);
  // No slip: no drag, and no NaN from the direction of a zero vector.
  const Vec3 none = drag_force(law, 0.7, air_d, air_rho, air_mu, u, u);
  EXPECT_EQ(none.x, 0.0);
  EXPECT_EQ(none.y, 0.0);
  EXPECT_EQ(none.z, 0.0);
}
