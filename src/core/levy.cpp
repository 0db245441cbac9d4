#include "levysim/core/levy.hpp"

#include <stdexcept>

namespace levysim {

PowerLaw::PowerLaw(double mu, double l_min, double l_max) : mu_(mu), l_min_(l_min), l_max_(l_max) {
  if (!(mu > 1.0) || !(l_min > 0.0) || !(l_max > l_min) || std::isnan(l_max))
    throw std::invalid_argument("PowerLaw needs mu > 1 and 0 < l_min < l_max");
  a_ = std::pow(l_min, 1.0 - mu);
  const double b = std::isinf(l_max) ? 0.0 : std::pow(l_max, 1.0 - mu);
  a_minus_b_ = a_ - b;
  inv_exponent_ = 1.0 / (1.0 - mu);
  c_ = (mu - 1.0) / a_minus_b_;
}

double PowerLaw::pdf(double l) const {
  if (l < l_min_ || l > l_max_) return 0.0;
  return c_ * std::pow(l, -mu_);
}

double PowerLaw::cdf(double l) const {
  if (l <= l_min_) return 0.0;
  if (l >= l_max_) return 1.0;
  return (a_ - std::pow(l, 1.0 - mu_)) / a_minus_b_;
}

double PowerLaw::moment(double k) const {
  const double e = k + 1.0 - mu_;
  if (std::abs(e) < 1e-12) return c_ * std::log(l_max_ / l_min_);
  if (std::isinf(l_max_) && e > 0.0) return std::numeric_limits<double>::infinity();
  const double top = std::isinf(l_max_) ? 0.0 : std::pow(l_max_, e);
  return c_ * (top - std::pow(l_min_, e)) / e;
}

double PowerLaw::variance() const {
  const double m = mean();
  return moment(2.0) - m * m;
}

MuEstimate estimate_mu_plain(std::span<const double> lengths, double l_min) {
  if (lengths.empty()) return {};
  double sum = 0.0;
  for (double l : lengths) sum += std::log(l / l_min);
  const double n = static_cast<double>(lengths.size());
  const double mu = 1.0 + n / sum;
  return {mu, (mu - 1.0) / std::sqrt(n)};
}

namespace {

// Mean and variance of ln(l / l_min) under the truncated law, as functions of
// m = mu - 1 and L = ln(l_max / l_min); a = m L. Series near m = 0, where the closed
// forms cancel catastrophically.
double log_mean(double m, double L) {
  const double a = m * L;
  if (std::abs(a) < 1e-4) return L / 2.0 - m * L * L / 12.0;
  return 1.0 / m - L / std::expm1(a);
}

double log_variance(double m, double L) {
  const double a = m * L;
  if (std::abs(a) < 1e-4) return L * L / 12.0;
  const double em1 = std::expm1(a);
  return 1.0 / (m * m) - L * L * (em1 + 1.0) / (em1 * em1);
}

}  // namespace

MuEstimate estimate_mu_from_log_mean(double target, double n, double ratio) {
  if (!(n > 0) || !(target > 0)) return {};
  if (std::isinf(ratio)) {
    const double mu = 1.0 + 1.0 / target;
    return {mu, (mu - 1.0) / std::sqrt(n)};
  }
  const double L = std::log(ratio);
  // log_mean is strictly decreasing in m: bisect.
  double lo = 0.05 - 1.0, hi = 20.0 - 1.0;
  if (target >= log_mean(lo, L))
    hi = lo;
  else if (target <= log_mean(hi, L))
    lo = hi;
  for (int i = 0; i < 200 && hi - lo > 1e-13; ++i) {
    const double mid = 0.5 * (lo + hi);
    (log_mean(mid, L) > target ? lo : hi) = mid;
  }
  const double m = 0.5 * (lo + hi);
  return {1.0 + m, 1.0 / std::sqrt(n * log_variance(m, L))};
}

MuEstimate estimate_mu_truncated(std::span<const double> lengths, double l_min, double l_max) {
  if (lengths.empty()) return {};
  double sum = 0.0;
  for (double l : lengths) sum += std::log(l / l_min);
  const double n = static_cast<double>(lengths.size());
  return estimate_mu_from_log_mean(sum / n, n, l_max / l_min);
}

}  // namespace levysim
