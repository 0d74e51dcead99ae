#include "dem/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace winnow {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double sqrt_half = 0.70710678118654752440;  // 1/sqrt(2)

void require(bool ok, const char* parameter, const std::string& reason) {
  if (!ok) throw SizeDistributionError(parameter, reason);
}

void require_diameter(double d, const char* parameter) {
  require(std::isfinite(d) && d > 0.0, parameter, fmt::format("must be a positive finite diameter (got {})", d));
}

void require_range(double d_min, double d_max) {
  require_diameter(d_min, "min");
  require_diameter(d_max, "max");
  require(d_max > d_min, "max", fmt::format("must exceed min = {} m (got {} m)", d_min, d_max));
}

// P(lo <= Z <= hi) for a standard normal Z, from whichever tail keeps the
// difference accurate (1 - Phi loses everything far above the median).
double normal_mass(double lo, double hi) {
  if (lo > 0.0) return 0.5 * (std::erfc(lo * sqrt_half) - std::erfc(hi * sqrt_half));
  if (hi < 0.0) return 0.5 * (std::erfc(-hi * sqrt_half) - std::erfc(-lo * sqrt_half));
  return 1.0 - 0.5 * std::erfc(-lo * sqrt_half) - 0.5 * std::erfc(hi * sqrt_half);
}

// Acklam's initial approximation of the inverse normal CDF (P. J. Acklam,
// "An algorithm for computing the inverse normal cumulative distribution
// function", 2003): rational functions in the centre and in the two tails.
double acklam(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  if (p < p_low || p > 1.0 - p_low) {
    const double q = std::sqrt(-2.0 * std::log(p < p_low ? p : 1.0 - p));
    const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                     ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p < p_low ? x : -x;
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

}  // namespace

SizeDistributionError::SizeDistributionError(std::string parameter, const std::string& reason)
    : std::invalid_argument("size distribution " + parameter + ": " + reason),
      parameter_(std::move(parameter)),
      reason_(reason) {}

double uniform_01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

double normal_cdf(double z) { return 0.5 * std::erfc(-z * sqrt_half); }

double inverse_normal_cdf(double p) {
  if (!(p > 0.0)) return -HUGE_VAL;
  if (!(p < 1.0)) return HUGE_VAL;
  const double x = acklam(p);
  // One Halley step on Phi(x) - p (Acklam's suggested refinement).
  const double e = normal_cdf(x) - p;
  const double u = e * std::sqrt(2.0 * pi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

SizeDistribution SizeDistribution::fixed(double diameter) {
  require_diameter(diameter, "diameter");
  SizeDistribution s;
  s.d_min_ = s.d_max_ = diameter;
  return s;
}

SizeDistribution SizeDistribution::discrete(const std::vector<double>& diameters, const std::vector<double>& fractions,
                                            SizeBasis by) {
  require(!diameters.empty(), "diameters", "must list at least one diameter");
  require(fractions.size() == diameters.size(), "fractions",
          fmt::format("has {} entries for {} diameters", fractions.size(), diameters.size()));
  double sum = 0.0;
  for (std::size_t i = 0; i < diameters.size(); ++i) {
    require_diameter(diameters[i], "diameters");
    require(std::isfinite(fractions[i]) && fractions[i] > 0.0, "fractions",
            fmt::format("must all be > 0 (entry {} is {})", i + 1, fractions[i]));
    sum += fractions[i];
  }
  require(std::fabs(sum - 1.0) <= 1e-6, "fractions", fmt::format("sum to {:.9g}; they must sum to 1 within 1e-6", sum));
  SizeDistribution s;
  s.kind_ = SizeKind::discrete;
  s.by_ = by;
  s.diameters_ = diameters;
  // Number weights: a mass fraction f of spheres of diameter d is f / d^3
  // spheres per unit of volume (times a constant that cancels).
  double total = 0.0;
  for (std::size_t i = 0; i < diameters.size(); ++i) {
    const double d = diameters[i];
    total += by == SizeBasis::number ? fractions[i] : fractions[i] / (d * d * d);
    s.cdf_.push_back(total);
  }
  for (double& c : s.cdf_) c /= total;
  s.cdf_.back() = 1.0;
  s.d_min_ = *std::min_element(diameters.begin(), diameters.end());
  s.d_max_ = *std::max_element(diameters.begin(), diameters.end());
  return s;
}

SizeDistribution SizeDistribution::uniform(double d_min, double d_max, SizeBasis by) {
  require_range(d_min, d_max);
  SizeDistribution s;
  s.kind_ = SizeKind::uniform;
  s.by_ = by;
  s.d_min_ = d_min;
  s.d_max_ = d_max;
  return s;
}

SizeDistribution SizeDistribution::lognormal(double d50, double sigma_g, double d_min, double d_max, SizeBasis by) {
  require_range(d_min, d_max);
  require_diameter(d50, "d50");
  require(d50 >= d_min && d50 <= d_max, "d50",
          fmt::format("must lie in [min, max] = [{}, {}] m (got {} m)", d_min, d_max, d50));
  require(std::isfinite(sigma_g) && sigma_g > 1.0, "sigma_g",
          fmt::format("must be > 1 (a geometric standard deviation; got {})", sigma_g));
  SizeDistribution s;
  s.kind_ = SizeKind::lognormal;
  s.by_ = by;
  s.d_min_ = d_min;
  s.d_max_ = d_max;
  s.sigma_ = std::log(sigma_g);
  // Hatch-Choate conversion (Hatch & Choate 1929; Hinds, Aerosol Technology,
  // 2nd ed., eq. 4.47): if the mass is log-normal with median d50 and
  // geometric deviation sigma_g, so is the number, with the same sigma_g and
  // the median exp(-3 ln^2 sigma_g) d50. Truncating the mass distribution to
  // [min, max] is truncating the number distribution there.
  s.mu_ = std::log(d50) - (by == SizeBasis::mass ? 3.0 * s.sigma_ * s.sigma_ : 0.0);
  double z_lo = (std::log(d_min) - s.mu_) / s.sigma_, z_hi = (std::log(d_max) - s.mu_) / s.sigma_;
  if (z_lo > 0.0) {  // all above the number median: sample the mirror image below it
    s.flip_ = -1.0;
    std::swap(z_lo, z_hi);
    z_lo = -z_lo;
    z_hi = -z_hi;
  }
  s.p_lo_ = normal_cdf(z_lo);
  s.p_hi_ = normal_cdf(z_hi);
  require(s.p_hi_ > s.p_lo_, "max", "[min, max] holds no measurable part of this distribution");
  return s;
}

double SizeDistribution::sample_radius(std::mt19937_64& rng) const {
  if (kind_ == SizeKind::fixed) return 0.5 * d_min_;
  const double u = uniform_01(rng);
  double d = d_min_;
  if (kind_ == SizeKind::discrete) {
    d = diameters_[std::size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin())];
  } else if (kind_ == SizeKind::uniform && by_ == SizeBasis::number) {
    d = d_min_ + u * (d_max_ - d_min_);
  } else if (kind_ == SizeKind::uniform) {
    // Number CDF of a pdf ~ d^-3 on [a, b]: F(d) = (a^-2 - d^-2) / (a^-2 - b^-2), inverted.
    const double ia2 = 1.0 / (d_min_ * d_min_), ib2 = 1.0 / (d_max_ * d_max_);
    d = 1.0 / std::sqrt(ia2 - u * (ia2 - ib2));
  } else {
    // Inverse CDF of the truncated normal in ln d.
    const double z = flip_ * inverse_normal_cdf(p_lo_ + u * (p_hi_ - p_lo_));
    d = std::exp(mu_ + sigma_ * z);
  }
  // Rounding must not step outside the truncation.
  return 0.5 * std::clamp(d, d_min_, d_max_);
}

double SizeDistribution::mean_volume() const {
  if (kind_ == SizeKind::fixed) {
    const double r = 0.5 * d_min_;
    return 4.0 / 3.0 * pi * r * r * r;  // the expression the reader used before sizes existed
  }
  const double a = d_min_, b = d_max_;
  double mean_d3 = 0.0;
  if (kind_ == SizeKind::discrete) {
    const std::vector<double> p = number_fractions();
    for (std::size_t i = 0; i < p.size(); ++i) mean_d3 += p[i] * diameters_[i] * diameters_[i] * diameters_[i];
  } else if (kind_ == SizeKind::uniform && by_ == SizeBasis::number) {
    mean_d3 = (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
  } else if (kind_ == SizeKind::uniform) {
    mean_d3 = 2.0 * a * a * b * b / (a + b);  // int d^3 d^-3 / int d^-3 over [a, b]
  } else {
    // E[d^3] of a truncated log-normal: exp(3 mu + 9 sigma^2 / 2) times the
    // normal mass of the truncation shifted by 3 sigma, over its own mass.
    const double z_a = (std::log(a) - mu_) / sigma_, z_b = (std::log(b) - mu_) / sigma_, s3 = 3.0 * sigma_;
    mean_d3 = std::exp(3.0 * mu_ + 4.5 * sigma_ * sigma_) * normal_mass(z_a - s3, z_b - s3) / normal_mass(z_a, z_b);
  }
  return pi / 6.0 * mean_d3;
}

std::vector<double> SizeDistribution::number_fractions() const {
  std::vector<double> p(cdf_.size());
  for (std::size_t i = 0; i < cdf_.size(); ++i) p[i] = cdf_[i] - (i ? cdf_[i - 1] : 0.0);
  return p;
}

}  // namespace winnow
