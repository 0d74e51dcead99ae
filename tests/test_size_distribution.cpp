// Size distributions: sample statistics of 200,000 draws (fixed seeds)
// against the analytic values, each within 5 standard errors of its
// estimator; exact truncation; reproducible sequences; refused parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dem/size_distribution.hpp"

using namespace winnow;

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr std::size_t n_samples = 200000;
constexpr double z_tol = 5.0;  // standard errors
constexpr double mm = 1e-3;

std::vector<double> diameters_of(const SizeDistribution& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> d(n_samples);
  for (double& x : d) x = 2.0 * s.sample_radius(rng);
  return d;
}

std::vector<double> volumes_of(const std::vector<double>& d) {
  std::vector<double> v;
  for (double x : d) v.push_back(pi / 6.0 * x * x * x);
  return v;
}

struct Estimate {
  double value, se;
};

// A sample mean and its standard error.
Estimate mean_of(const std::vector<double>& y) {
  double s = 0.0, s2 = 0.0;
  for (double x : y) s += x;
  const double m = s / double(y.size());
  for (double x : y) s2 += (x - m) * (x - m);
  return {m, std::sqrt(s2 / double(y.size() - 1) / double(y.size()))};
}

// sum(y) / sum(x) (a weighted mean: y = weight * quantity, x = weight) and
// its standard error by the delta method, sqrt(sum (y - R x)^2) / sum x.
Estimate ratio_of(const std::vector<double>& y, const std::vector<double>& x) {
  double sy = 0.0, sx = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) sy += y[k], sx += x[k];
  const double r = sy / sx;
  double e2 = 0.0;
  for (std::size_t k = 0; k < y.size(); ++k) e2 += (y[k] - r * x[k]) * (y[k] - r * x[k]);
  return {r, std::sqrt(e2) / sx};
}

// y[k] = f(d[k]) * w[k].
template <class F>
std::vector<double> weighted(const std::vector<double>& d, const std::vector<double>& w, F f) {
  std::vector<double> y(d.size());
  for (std::size_t k = 0; k < d.size(); ++k) y[k] = f(d[k]) * w[k];
  return y;
}

// The fraction of samples for which `pred` holds, with its standard error.
template <class P>
Estimate fraction_of(const std::vector<double>& d, P pred) {
  const double n = double(d.size());
  const double p = double(std::count_if(d.begin(), d.end(), pred)) / n;
  return {p, std::sqrt(p * (1.0 - p) / n)};
}

#define EXPECT_WITHIN_SE(estimate, expected)                                                              \
  do {                                                                                                    \
    const Estimate e_ = (estimate);                                                                       \
    EXPECT_NEAR(e_.value, (expected), z_tol * e_.se) << #estimate << " (standard error " << e_.se << ")"; \
  } while (0)

// The number CDF of a log-normal with log-median mu and log-sd sigma,
// truncated to [a, b], at d (computed here independently of the library).
double truncated_lognormal_cdf(double d, double mu, double sigma, double a, double b) {
  auto phi = [&](double x) { return 0.5 * std::erfc(-(std::log(x) - mu) / (sigma * std::sqrt(2.0))); };
  return (phi(d) - phi(a)) / (phi(b) - phi(a));
}

}  // namespace

// Three diameters by number: the fractions, the number mean and the
// mass-weighted mean diameter sum d^4 / sum d^3 (De Brouckere, D[4,3]).
TEST(SizeDistribution, DiscreteByNumber) {
  const std::vector<double> dia = {1 * mm, 2 * mm, 3 * mm}, f = {0.5, 0.3, 0.2};
  const SizeDistribution s = SizeDistribution::discrete(dia, f, SizeBasis::number);
  const std::vector<double> d = diameters_of(s, 11), v = volumes_of(d);
  for (double x : d) ASSERT_TRUE(x == dia[0] || x == dia[1] || x == dia[2]) << x;
  for (std::size_t i = 0; i < 3; ++i) EXPECT_WITHIN_SE(fraction_of(d, [&](double x) { return x == dia[i]; }), f[i]);
  EXPECT_WITHIN_SE(mean_of(d), 1.7 * mm);
  // (0.5 + 0.3 * 16 + 0.2 * 81) / (0.5 + 0.3 * 8 + 0.2 * 27) mm = 21.5 / 8.3 mm.
  EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [](double x) { return x; }), v), 21.5 / 8.3 * mm);
  EXPECT_NEAR(s.mean_volume(), pi / 6.0 * 8.3 * mm * mm * mm, 1e-14 * s.mean_volume());
  EXPECT_DOUBLE_EQ(s.min_radius(), 0.5 * mm);
  EXPECT_DOUBLE_EQ(s.max_radius(), 1.5 * mm);
}

// The same diameters by mass: the mass-weighted mean diameter is sum f d,
// each diameter's share of the sampled volume is its fraction, and the
// number fractions are f / d^3, renormalised.
TEST(SizeDistribution, DiscreteByMass) {
  const std::vector<double> dia = {1 * mm, 2 * mm, 3 * mm}, f = {0.2, 0.3, 0.5};
  const SizeDistribution s = SizeDistribution::discrete(dia, f, SizeBasis::mass);
  const std::vector<double> d = diameters_of(s, 12), v = volumes_of(d);
  EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [](double x) { return x; }), v), 2.3 * mm);
  const double w[3] = {0.2, 0.3 / 8.0, 0.5 / 27.0}, total = w[0] + w[1] + w[2];
  double number_mean = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_WITHIN_SE(fraction_of(d, [&](double x) { return x == dia[i]; }), w[i] / total);
    EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [&](double x) { return x == dia[i] ? 1.0 : 0.0; }), v), f[i]);
    EXPECT_NEAR(s.number_fractions()[i], w[i] / total, 1e-15);
    number_mean += w[i] / total * dia[i];
  }
  EXPECT_WITHIN_SE(mean_of(d), number_mean);
}

// Uniform by number on [1, 3] mm: mean 2 mm, variance (b - a)^2 / 12 (the
// sample variance has standard error sqrt((mu4 - sigma^4) / n), mu4 =
// (b - a)^4 / 80); and each draw is a + u (b - a) with u from the top 53
// bits of one generator output.
TEST(SizeDistribution, UniformByNumber) {
  const double a = 1 * mm, b = 3 * mm;
  const SizeDistribution s = SizeDistribution::uniform(a, b, SizeBasis::number);
  const std::vector<double> d = diameters_of(s, 13);
  for (double x : d) ASSERT_TRUE(x >= a && x <= b) << x;
  EXPECT_WITHIN_SE(mean_of(d), 2 * mm);
  const double m = mean_of(d).value, var = (b - a) * (b - a) / 12.0, mu4 = std::pow(b - a, 4) / 80.0;
  double s2 = 0.0;
  for (double x : d) s2 += (x - m) * (x - m);
  EXPECT_NEAR(s2 / double(n_samples - 1), var, z_tol * std::sqrt((mu4 - var * var) / double(n_samples)));
  std::mt19937_64 raw(13);
  EXPECT_EQ(d[0], 2.0 * (0.5 * (a + double(raw() >> 11) * 0x1.0p-53 * (b - a))));
  EXPECT_NEAR(s.mean_volume(), pi / 6.0 * (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a)), 1e-15 * s.mean_volume());
}

// Uniform by mass on [1, 3] mm: half the sampled volume lies below 2 mm and
// a quarter below 1.5 mm; by number, a fraction (a^-2 - m^-2) / (a^-2 -
// b^-2) = 0.84375 of the spheres lies below m = 2 mm.
TEST(SizeDistribution, UniformByMass) {
  const double a = 1 * mm, b = 3 * mm;
  const SizeDistribution s = SizeDistribution::uniform(a, b, SizeBasis::mass);
  const std::vector<double> d = diameters_of(s, 14), v = volumes_of(d);
  for (double x : d) ASSERT_TRUE(x >= a && x <= b) << x;
  EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [](double x) { return x < 2 * mm ? 1.0 : 0.0; }), v), 0.5);
  EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [](double x) { return x < 1.5 * mm ? 1.0 : 0.0; }), v), 0.25);
  EXPECT_WITHIN_SE(fraction_of(d, [](double x) { return x < 2 * mm; }), 0.84375);
}

// Log-normal by number, d50 = 1 mm, sigma_g = 1.5, truncated 11 standard
// deviations out (so it is untruncated in effect): the sample median (of ln
// d: standard error sqrt(pi / 2) sigma / sqrt(n)) and the geometric
// standard deviation (of ln d: standard error sigma / sqrt(2 n)).
TEST(SizeDistribution, LognormalByNumber) {
  const double sigma = std::log(1.5);
  const SizeDistribution s = SizeDistribution::lognormal(1 * mm, 1.5, 0.01 * mm, 100 * mm, SizeBasis::number);
  std::vector<double> ln_d;
  for (double x : diameters_of(s, 15)) ln_d.push_back(std::log(x));
  std::vector<double> sorted = ln_d;
  std::nth_element(sorted.begin(), sorted.begin() + n_samples / 2, sorted.end());
  const double n = double(n_samples);
  EXPECT_NEAR(sorted[n_samples / 2], std::log(1 * mm), z_tol * std::sqrt(pi / 2.0) * sigma / std::sqrt(n));
  const double m = mean_of(ln_d).value;
  double s2 = 0.0;
  for (double x : ln_d) s2 += (x - m) * (x - m);
  EXPECT_NEAR(std::sqrt(s2 / (n - 1.0)), sigma, z_tol * sigma / std::sqrt(2.0 * n));
  EXPECT_WITHIN_SE(mean_of(ln_d), std::log(1 * mm));
}

// Log-normal by mass, d50 = 1 mm, sigma_g = 1.5, wide truncation: the mass
// median diameter of the sample (half the sampled volume in smaller
// spheres) is d50. Its standard error in ln d, from the estimating equation
// sum v (1[d < m] - 1/2) = 0, is sqrt(E[v^2] / E[v]^2 * pi sigma^2 / (2 n)).
// The volume-weighted mean and variance of ln d are ln d50 and sigma^2, and
// the number median is exp(-3 sigma^2) d50 (Hatch-Choate).
TEST(SizeDistribution, LognormalByMass) {
  const double sigma = std::log(1.5), n = double(n_samples);
  const SizeDistribution s = SizeDistribution::lognormal(1 * mm, 1.5, 0.01 * mm, 100 * mm, SizeBasis::mass);
  std::vector<double> d = diameters_of(s, 16);
  std::sort(d.begin(), d.end());
  const std::vector<double> v = volumes_of(d);
  double total = 0.0, v2 = 0.0;
  for (double x : v) total += x, v2 += x * x;
  double below = 0.0, mass_median = 0.0;
  for (std::size_t k = 0; k < d.size() && below < 0.5 * total; ++k) below += v[k], mass_median = d[k];
  const double ev = total / n, ev2 = v2 / n;
  const double se_mass_median = std::sqrt(ev2 / (ev * ev) * pi * sigma * sigma / (2.0 * n));
  EXPECT_NEAR(std::log(mass_median), std::log(1 * mm), z_tol * se_mass_median);
  EXPECT_WITHIN_SE(ratio_of(weighted(d, v, [](double x) { return std::log(x); }), v), std::log(1 * mm));
  EXPECT_WITHIN_SE(
      ratio_of(weighted(d, v, [](double x) { return std::pow(std::log(x / mm), 2); }), v), sigma * sigma);
  const double count_median = d[n_samples / 2];  // d is sorted
  EXPECT_NEAR(std::log(count_median), std::log(1 * mm) - 3.0 * sigma * sigma,
              z_tol * std::sqrt(pi / 2.0) * sigma / std::sqrt(n));
}

// Truncation holds exactly, also where the range lies wholly above the
// number median (d50 = 1 mm by mass, sigma_g = 2: the number median is
// 0.24 mm, below min = 0.8 mm; sampled through the mirror image). The
// sample CDF at 1 mm and 1.2 mm matches the truncated log-normal's.
TEST(SizeDistribution, TruncationIsExact) {
  const double a = 0.8 * mm, b = 1.5 * mm, sigma = std::log(2.0);
  const double mu = std::log(1 * mm) - 3.0 * sigma * sigma;
  const SizeDistribution s = SizeDistribution::lognormal(1 * mm, 2.0, a, b, SizeBasis::mass);
  const std::vector<double> d = diameters_of(s, 17);
  const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
  EXPECT_GE(*lo, a);
  EXPECT_LE(*hi, b);
  EXPECT_LT(*lo, a + 1e-3 * (b - a));  // both ends are reached
  EXPECT_GT(*hi, b - 1e-3 * (b - a));
  for (double at : {1.0 * mm, 1.2 * mm})
    EXPECT_WITHIN_SE(fraction_of(d, [&](double x) { return x < at; }), truncated_lognormal_cdf(at, mu, sigma, a, b));
  EXPECT_DOUBLE_EQ(s.min_radius(), 0.4 * mm);
  EXPECT_DOUBLE_EQ(s.max_radius(), 0.75 * mm);
  // By number, truncated close on one side.
  const SizeDistribution t = SizeDistribution::lognormal(1 * mm, 1.3, 0.9 * mm, 3 * mm, SizeBasis::number);
  for (double x : diameters_of(t, 18)) ASSERT_TRUE(x >= 0.9 * mm && x <= 3 * mm) << x;
}

// mean_volume() (analytic) against the sample mean of pi d^3 / 6.
TEST(SizeDistribution, MeanVolumeMatchesTheSample) {
  const std::vector<SizeDistribution> cases = {
      SizeDistribution::discrete({1 * mm, 2 * mm, 3 * mm}, {0.2, 0.3, 0.5}, SizeBasis::mass),
      SizeDistribution::uniform(1 * mm, 3 * mm, SizeBasis::number),
      SizeDistribution::uniform(1 * mm, 3 * mm, SizeBasis::mass),
      SizeDistribution::lognormal(1 * mm, 1.3, 0.5 * mm, 2 * mm, SizeBasis::number),
      SizeDistribution::lognormal(1 * mm, 1.3, 0.5 * mm, 2 * mm, SizeBasis::mass),
      SizeDistribution::lognormal(1 * mm, 2.0, 0.8 * mm, 1.5 * mm, SizeBasis::mass)};
  std::uint64_t seed = 20;
  for (const SizeDistribution& s : cases) {
    const Estimate e = mean_of(volumes_of(diameters_of(s, seed++)));
    EXPECT_NEAR(s.mean_volume(), e.value, z_tol * e.se) << "case " << seed - 20 << " (standard error " << e.se << ")";
  }
  const double r = 0.7 * mm;
  EXPECT_EQ(SizeDistribution::fixed(2.0 * r).mean_volume(), 4.0 / 3.0 * pi * r * r * r);
}

// The same generator state gives the same sizes, bit for bit, and a fixed
// size draws nothing from the generator.
TEST(SizeDistribution, SameSeedSameSequence) {
  const SizeDistribution s = SizeDistribution::lognormal(1 * mm, 1.3, 0.5 * mm, 2 * mm, SizeBasis::mass);
  std::mt19937_64 a(99), b(99), c(100);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(s.sample_radius(a), s.sample_radius(b)) << k;
  std::mt19937_64 copy = a;  // a saved state continues identically
  for (int k = 0; k < 100; ++k) ASSERT_EQ(s.sample_radius(a), s.sample_radius(copy)) << k;
  int same = 0;
  for (int k = 0; k < 1000; ++k) same += s.sample_radius(b) == s.sample_radius(c);
  EXPECT_EQ(same, 0);
  std::mt19937_64 untouched(5), used(5);
  EXPECT_EQ(SizeDistribution::fixed(1 * mm).sample_radius(used), 0.5 * mm);
  EXPECT_EQ(used, untouched);
}

// The inverse normal CDF against reference values (Python's
// statistics.NormalDist, Wichura's AS241), and over 1e-300 < p < 1/2 by
// its residual: (Phi(x) - p) / phi(x) is the error in x to first order.
// (Not Phi(x) - p relative to p: far out, one ulp of x moves Phi by x^2
// ulps, e.g. 1e-13 relative at x = -28.)
TEST(SizeDistribution, InverseNormalCdf) {
  const std::pair<double, double> ref[] = {{0.975, 1.9599639845400536},   {0.5, 0.0},
                                           {1e-10, -6.361340902404056},   {0.001, -3.090232306167813},
                                           {0.02425, -1.9729610513118845}, {0.3, -0.5244005127080407},
                                           {0.999, 3.090232306167813},    {1e-300, -37.0470962993612}};
  for (auto [p, x] : ref) EXPECT_NEAR(inverse_normal_cdf(p), x, 1e-14 * std::fmax(1.0, std::fabs(x))) << p;
  for (double p = 1e-300; p < 0.5; p *= 3.7) {
    const double x = inverse_normal_cdf(p), density = std::exp(-0.5 * x * x) / std::sqrt(2.0 * pi);
    EXPECT_LT(std::fabs(normal_cdf(x) - p) / density, 1e-14 * std::fmax(1.0, std::fabs(x))) << p;
  }
}

TEST(SizeDistribution, RefusesBadParameters) {
  auto refused = [](auto make) -> std::pair<std::string, std::string> {
    try {
      make();
    } catch (const SizeDistributionError& e) {
      return {e.parameter(), e.what()};
    }
    return {"", "accepted"};
  };
  auto [p1, m1] = refused([] { SizeDistribution::discrete({1 * mm, 2 * mm}, {0.5, 0.4}, SizeBasis::number); });
  EXPECT_EQ(p1, "fractions");
  EXPECT_NE(m1.find("sum to 0.9;"), std::string::npos) << m1;
  auto [p2, m2] = refused([] { SizeDistribution::discrete({1 * mm, 2 * mm}, {1.0, 0.0}, SizeBasis::mass); });
  EXPECT_EQ(p2, "fractions") << m2;
  auto [p3, m3] = refused([] { SizeDistribution::discrete({1 * mm}, {0.5, 0.5}, SizeBasis::mass); });
  EXPECT_NE(m3.find("has 2 entries for 1 diameters"), std::string::npos) << m3;
  EXPECT_EQ(refused([] { SizeDistribution::discrete({-1 * mm, 1 * mm}, {0.5, 0.5}, SizeBasis::number); }).first,
            "diameters");
  EXPECT_EQ(refused([] { SizeDistribution::uniform(2 * mm, 2 * mm, SizeBasis::number); }).first, "max");
  EXPECT_EQ(refused([] { SizeDistribution::lognormal(1 * mm, 1.0, 0.5 * mm, 2 * mm, SizeBasis::mass); }).first,
            "sigma_g");
  EXPECT_EQ(refused([] { SizeDistribution::lognormal(3 * mm, 1.3, 0.5 * mm, 2 * mm, SizeBasis::mass); }).first, "d50");
  EXPECT_EQ(refused([] { SizeDistribution::fixed(0.0); }).first, "diameter");
  // Within 1e-6 of 1 is accepted.
  EXPECT_EQ(refused([] { SizeDistribution::discrete({1 * mm, 2 * mm}, {0.5, 0.5000005}, SizeBasis::number); }).second,
            "accepted");
}
