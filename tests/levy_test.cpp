#include "levysim/core/levy.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "stats.hpp"

namespace levysim {
namespace {

using test::ks_critical_001;
using test::ks_statistic;

std::vector<double> draw(const PowerLaw& law, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(n);
  for (auto& v : x) v = law.sample(rng);
  return x;
}

TEST(PowerLaw, MomentsMatchScienceExample) {
  // docs/model.md section 4: mu = 2, l_min = 1, l_max = 1000: mean 6.9147, variance 952.19.
  const PowerLaw law(2.0, 1.0, 1000.0);
  EXPECT_NEAR(law.mean(), 6.9147, 5e-5);
  EXPECT_NEAR(law.variance(), 952.19, 5e-3);
  EXPECT_NEAR(law.cdf(1.0), 0.0, 1e-15);
  EXPECT_NEAR(law.cdf(1000.0), 1.0, 1e-15);
  EXPECT_NEAR(law.cdf(2.0), (1.0 - 0.5) / (1.0 - 0.001), 1e-12);
}

TEST(PowerLaw, QuantileInvertsCdf) {
  for (double mu : {1.1, 1.5, 2.0, 2.5, 3.0}) {
    for (double lmax : {100.0, kInf}) {
      const PowerLaw law(mu, 0.5, lmax);
      for (double u : {0.0, 0.1, 0.5, 0.9, 0.999}) EXPECT_NEAR(law.cdf(law.quantile(u)), u, 1e-9);
      EXPECT_NEAR(law.quantile(0.0), 0.5, 1e-12);
    }
  }
}

TEST(PowerLaw, SamplesPassKolmogorovSmirnov) {
  for (double mu : {1.2, 2.0, 2.8}) {
    for (double lmax : {1000.0, kInf}) {
      const PowerLaw law(mu, 1.0, lmax);
      const auto x = draw(law, 100000, 11);
      EXPECT_LT(ks_statistic(x, [&](double l) { return law.cdf(l); }), ks_critical_001(x.size()))
          << "mu " << mu << " l_max " << lmax;
    }
  }
}

TEST(PowerLaw, SampleMeanAndVarianceWithinStandardErrors) {
  const PowerLaw law(2.0, 1.0, 1000.0);
  const auto x = draw(law, 1000000, 3);
  const double n = static_cast<double>(x.size());
  const double m = law.mean(), var = law.variance();
  // Standard error of the sample variance from the fourth central moment.
  const double m2 = law.moment(2), m3 = law.moment(3), m4 = law.moment(4);
  const double mu4 = m4 - 4 * m * m3 + 6 * m * m * m2 - 3 * m * m * m * m;
  EXPECT_NEAR(test::mean(x), m, 4 * std::sqrt(var / n));
  EXPECT_NEAR(test::variance(x), var, 4 * std::sqrt((mu4 - var * var) / n));
}

TEST(PowerLaw, RejectsBadParameters) {
  EXPECT_THROW(PowerLaw(1.0, 1.0, 10.0), std::invalid_argument);
  EXPECT_THROW(PowerLaw(2.0, 0.0, 10.0), std::invalid_argument);
  EXPECT_THROW(PowerLaw(2.0, 5.0, 5.0), std::invalid_argument);
}

TEST(MuEstimate, PlainRecoversUntruncatedMu) {
  for (double mu : {1.5, 2.0, 2.5}) {
    const auto x = draw(PowerLaw(mu, 2.0, kInf), 100000, 5);
    const auto e = estimate_mu_plain(x, 2.0);
    EXPECT_NEAR(e.mu, mu, 4 * e.standard_error);
    EXPECT_NEAR(e.standard_error, (mu - 1) / std::sqrt(1e5), 1e-3);
  }
}

TEST(MuEstimate, TruncatedRecoversMuWherePlainIsBiased) {
  // docs/model.md section 13: for l_max / l_min = 1000 the plain estimator returns about 1.33
  // for 1.1.
  const auto x = draw(PowerLaw(1.1, 1.0, 1000.0), 100000, 6);
  const auto plain = estimate_mu_plain(x, 1.0);
  const auto trunc = estimate_mu_truncated(x, 1.0, 1000.0);
  EXPECT_NEAR(plain.mu, 1.327, 0.01);
  EXPECT_NEAR(trunc.mu, 1.1, 4 * trunc.standard_error);
  for (double mu : {1.5, 2.0, 2.5}) {
    const auto y = draw(PowerLaw(mu, 1.0, 1000.0), 100000, 7);
    const auto e = estimate_mu_truncated(y, 1.0, 1000.0);
    EXPECT_NEAR(e.mu, mu, 4 * e.standard_error) << mu;
  }
}

TEST(MuEstimate, SufficientStatisticFormAgrees) {
  const auto x = draw(PowerLaw(2.0, 1.0, 100.0), 1000, 8);
  double s = 0;
  for (double l : x) s += std::log(l);
  const auto a = estimate_mu_truncated(x, 1.0, 100.0);
  const auto b = estimate_mu_from_log_mean(s / 1000.0, 1000.0, 100.0);
  EXPECT_DOUBLE_EQ(a.mu, b.mu);
  EXPECT_TRUE(std::isnan(estimate_mu_plain({}, 1.0).mu));
}

TEST(Directions, UniformOnTheCircle) {
  // Chi-square over 36 angle bins; 35 degrees of freedom, critical value 66.6 at 0.001.
  Rng rng(9);
  const int n = 360000, bins = 36;
  std::vector<int> count(bins, 0);
  for (int i = 0; i < n; ++i) {
    const Vec3 d = random_direction_2d(rng);
    ASSERT_NEAR(d.norm(), 1.0, 1e-12);
    ASSERT_EQ(d.z(), 0.0);
    const double a = std::atan2(d.y(), d.x()) + std::numbers::pi;
    ++count[std::min(bins - 1, static_cast<int>(a / (2 * std::numbers::pi) * bins))];
  }
  double chi2 = 0;
  const double expect = static_cast<double>(n) / bins;
  for (int c : count) chi2 += (c - expect) * (c - expect) / expect;
  EXPECT_LT(chi2, 66.6);
}

TEST(Directions, UniformOnTheSphere) {
  // Archimedes: z is uniform on [-1, 1]; and phi is uniform, independently.
  Rng rng(10);
  const int n = 100000;
  std::vector<double> z(n), phi(n);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 d = random_direction_3d(rng);
    ASSERT_NEAR(d.norm(), 1.0, 1e-12);
    z[i] = d.z();
    phi[i] = std::atan2(d.y(), d.x());
    sum += d;
  }
  EXPECT_LT(ks_statistic(z, [](double v) { return (v + 1) / 2; }), ks_critical_001(n));
  EXPECT_LT(
      ks_statistic(phi, [](double v) { return (v + std::numbers::pi) / (2 * std::numbers::pi); }),
      ks_critical_001(n));
  // Each component of the mean has standard deviation 1 / sqrt(3 n).
  EXPECT_LT(sum.norm() / n, 4 * std::sqrt(3.0) / std::sqrt(3.0 * n));
}

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  Rng a(42, Stream::Search), b(42, Stream::Search), c(42, Stream::Rewards);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
  }
  Rng r(1);
  for (int i = 0; i < 1000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_LT(r.below(7), 7u);
  }
}

}  // namespace
}  // namespace levysim
