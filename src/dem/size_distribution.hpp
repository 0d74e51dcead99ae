#pragma once
// Sphere size distributions for insertion: one diameter, a list of
// diameters with fractions, a uniform range or a truncated log-normal, the
// fractions given by number or by mass. Host code.
//
// Sampling uses only the raw output of std::mt19937_64 (whose sequence the
// C++ standard fixes) and this file's own transforms: a uniform double from
// the 53 high bits and inverse CDFs. std::uniform_real_distribution and
// std::normal_distribution are avoided because their output differs between
// standard libraries, and a case must give the same spheres everywhere.
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace winnow {

enum class SizeKind { fixed, discrete, uniform, lognormal };
// What the fractions (or the pdf) of a distribution count: numbers of
// particles, or their mass (volume: all spheres of one insertion share a
// density).
enum class SizeBasis { number, mass };

// A refused parameter: parameter() names it as the case file does (d50,
// sigma_g, min, max, diameters, fractions, diameter), reason() says why.
class SizeDistributionError : public std::invalid_argument {
 public:
  SizeDistributionError(std::string parameter, const std::string& reason);
  const std::string& parameter() const { return parameter_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string parameter_, reason_;
};

class SizeDistribution {
 public:
  // A fixed diameter of 0: invalid until a factory below replaces it.
  SizeDistribution() = default;

  // The factories validate and throw SizeDistributionError.
  static SizeDistribution fixed(double diameter);
  // Fractions must be > 0 and sum to 1 within 1e-6 (a sum further off is
  // refused rather than normalised: it is most likely a typo).
  static SizeDistribution discrete(const std::vector<double>& diameters, const std::vector<double>& fractions,
                                   SizeBasis by);
  // Diameter uniform on [d_min, d_max] by number, or (by mass) with the
  // mass uniform there, i.e. a number pdf proportional to d^-3.
  static SizeDistribution uniform(double d_min, double d_max, SizeBasis by);
  // ln d normal with median d50 and geometric standard deviation sigma_g
  // (> 1), truncated to [d_min, d_max] (d_min <= d50 <= d_max). d50 and
  // sigma_g describe the distribution before truncation.
  static SizeDistribution lognormal(double d50, double sigma_g, double d_min, double d_max, SizeBasis by);

  // One radius; consumes nothing from rng for a fixed size (so a fixed size
  // leaves the generator's sequence to the positions, as before sizes existed).
  double sample_radius(std::mt19937_64& rng) const;
  double min_radius() const { return 0.5 * d_min_; }
  double max_radius() const { return 0.5 * d_max_; }
  // Mean sphere volume per particle (by number), m^3, exact.
  double mean_volume() const;

  SizeKind kind() const { return kind_; }
  SizeBasis basis() const { return by_; }
  bool is_fixed() const { return kind_ == SizeKind::fixed; }
  // Discrete: the diameters and their fractions by number.
  const std::vector<double>& diameters() const { return diameters_; }
  std::vector<double> number_fractions() const;

 private:
  SizeKind kind_ = SizeKind::fixed;
  SizeBasis by_ = SizeBasis::number;
  double d_min_ = 0.0, d_max_ = 0.0;  // fixed: both the diameter
  std::vector<double> diameters_, cdf_;  // discrete: cumulative number fractions, last exactly 1
  // lognormal: ln d = mu + sigma z, z standard normal; the truncation is
  // z in [z_lo, z_hi] after multiplying by flip (+1 or -1; -1 when the range
  // lies above the median, so that the CDF values used stay below 1/2 where
  // they are accurate), with CDF values p_lo, p_hi.
  double mu_ = 0.0, sigma_ = 0.0, flip_ = 1.0, p_lo_ = 0.0, p_hi_ = 0.0;
};

// A uniform double in [0, 1) from the 53 high bits of one generator output.
double uniform_01(std::mt19937_64& rng);
// The standard normal CDF and its inverse (Acklam's rational approximation,
// relative error 1.15e-9, then one Halley step against std::erfc, which
// brings it to about machine precision). Exposed for tests.
double normal_cdf(double z);
double inverse_normal_cdf(double p);

}  // namespace winnow
