#pragma once
// Small statistics helpers for the seeded statistical tests.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace levysim::test {

// Kolmogorov-Smirnov statistic of a sample against a continuous CDF.
inline double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}

// One-sample KS critical value at significance 0.001: 1.949 / sqrt(n) (asymptotic).
inline double ks_critical_001(std::size_t n) {
  return 1.949 / std::sqrt(static_cast<double>(n));
}

inline double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

inline double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

}  // namespace levysim::test
