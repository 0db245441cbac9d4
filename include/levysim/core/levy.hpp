#pragma once
/// @file levy.hpp
/// The truncated power law of flight lengths, random directions, and the
/// maximum-likelihood estimators of the exponent mu (docs/model.md, section 4).

#include <cmath>
#include <limits>
#include <span>

#include "levysim/core/rng.hpp"
#include "levysim/core/types.hpp"

namespace levysim {

/// p(l) = C l^-mu on [l_min, l_max] (metres), C = (mu - 1) / (l_min^(1-mu) - l_max^(1-mu)).
/// l_max may be +infinity (the untruncated Pareto law). Requires mu > 1, 0 < l_min < l_max.
class PowerLaw {
 public:
  PowerLaw(double mu, double l_min, double l_max);

  double mu() const { return mu_; }
  double l_min() const { return l_min_; }
  double l_max() const { return l_max_; }

  /// Inverse CDF at u in [0, 1):
  /// l = (l_min^(1-mu) - u (l_min^(1-mu) - l_max^(1-mu)))^(1/(1-mu)).
  double quantile(double u) const {
    const double x = a_ - u * a_minus_b_;
    // Inverse-square walks are the common case; 1/x is exact and much cheaper than pow.
    return inv_exponent_ == -1.0 ? 1.0 / x : std::pow(x, inv_exponent_);
  }
  double sample(Rng& rng) const { return quantile(rng.uniform()); }

  double pdf(double l) const;
  /// F(l) = (l_min^(1-mu) - l^(1-mu)) / (l_min^(1-mu) - l_max^(1-mu)).
  double cdf(double l) const;
  /// <l^k> = C (l_max^(k+1-mu) - l_min^(k+1-mu)) / (k+1-mu), or C ln(l_max/l_min) when
  /// k+1 = mu; +infinity when it diverges.
  double moment(double k) const;
  double mean() const { return moment(1.0); }
  double variance() const;

 private:
  double mu_, l_min_, l_max_;
  double a_;             // l_min^(1-mu)
  double a_minus_b_;     // l_min^(1-mu) - l_max^(1-mu)
  double inv_exponent_;  // 1 / (1 - mu)
  double c_;             // normalisation C
};

/// Uniform direction on the unit circle (z = 0), i.e. theta ~ U[0, 2 pi), drawn by
/// rejection from the square (von Neumann): exact, and cheaper than sin and cos.
inline Vec3 random_direction_2d(Rng& rng) {
  for (;;) {
    const double x = 2.0 * rng.uniform() - 1.0, y = 2.0 * rng.uniform() - 1.0;
    const double s = x * x + y * y;
    if (s > 1e-300 && s <= 1.0) {
      const double inv = 1.0 / std::sqrt(s);
      return {x * inv, y * inv, 0.0};
    }
  }
}

/// Uniform direction on the unit sphere, the law of (sqrt(1-z^2) cos phi,
/// sqrt(1-z^2) sin phi, z) with z ~ U[-1, 1], phi ~ U[0, 2 pi); drawn by Marsaglia's
/// (1972) method: (x, y) uniform in the unit disc, s = x^2 + y^2, direction
/// (2x sqrt(1-s), 2y sqrt(1-s), 1-2s).
inline Vec3 random_direction_3d(Rng& rng) {
  for (;;) {
    const double x = 2.0 * rng.uniform() - 1.0, y = 2.0 * rng.uniform() - 1.0;
    const double s = x * x + y * y;
    if (s < 1.0) {
      const double f = 2.0 * std::sqrt(1.0 - s);
      return {x * f, y * f, 1.0 - 2.0 * s};
    }
  }
}

inline Vec3 random_direction(Rng& rng, int dimensions) {
  return dimensions == 2 ? random_direction_2d(rng) : random_direction_3d(rng);
}

/// An estimate of mu with its asymptotic standard error.
struct MuEstimate {
  double mu = std::numeric_limits<double>::quiet_NaN();
  double standard_error = std::numeric_limits<double>::quiet_NaN();
};

/// Untruncated (Pareto) maximum likelihood: mu = 1 + n / sum(ln(l_i / l_min)),
/// standard error (mu - 1) / sqrt(n). Biased when the data were truncated at l_max.
MuEstimate estimate_mu_plain(std::span<const double> lengths, double l_min);

/// Truncated maximum likelihood on [l_min, l_max]: solves
/// E_mu[ln(l / l_min)] = mean(ln(l_i / l_min)) (the likelihood is concave in mu), with
/// standard error 1 / sqrt(n Var_mu[ln l]). Searches mu in [0.05, 20].
MuEstimate estimate_mu_truncated(std::span<const double> lengths, double l_min, double l_max);

/// The same from the sufficient statistic: mean_log = mean(ln(l_i / l_min)) over n
/// lengths. l_max = +inf gives the plain estimator.
MuEstimate estimate_mu_from_log_mean(double mean_log, double n, double l_max_over_l_min);

}  // namespace levysim
