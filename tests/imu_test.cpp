// The IMU's noise model and the Mahony filter against their analysis, and flight on the
// estimate. Tolerances: a few standard errors of the estimated statistic, given with each.
#include "levysim/vehicle/imu.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"
#include "levysim/physics/quadrotor.hpp"

namespace levysim {
namespace {

constexpr double kG = 9.81;

TEST(Imu, WhiteNoiseAndBiasWalkHaveTheirDensities) {
  ImuParams p = bmi088();
  p.gyro_bias_walk = p.accel_bias_walk = 0;
  Imu imu(p, Rng(11));
  const int n = 200000;
  double sg = 0, sa = 0;
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.measure(Vec3::Zero(), Vec3(0, 0, kG));
    sg += s.gyro.squaredNorm();
    sa += (s.accel - Vec3(0, 0, kG)).squaredNorm();
  }
  // sigma = N sqrt(rate) per axis; 3n samples: the variance's relative SE is sqrt(2 / 3n)
  // = 0.18%, so 1% is over 5 SE.
  EXPECT_NEAR(sg / (3 * n), p.gyro_noise * p.gyro_noise * p.rate,
              0.01 * p.gyro_noise * p.gyro_noise * p.rate);
  EXPECT_NEAR(sa / (3 * n), p.accel_noise * p.accel_noise * p.rate,
              0.01 * p.accel_noise * p.accel_noise * p.rate);
  // Bias random walk: after T s its variance is B^2 T per axis. 300 IMUs x 3 axes: the
  // variance's relative SE is sqrt(2 / 900) = 4.7%; 20% is over 4 SE.
  ImuParams q = bmi088();
  q.gyro_bias_walk = 1e-3;
  const double T = 2.0;
  double var = 0;
  for (int i = 0; i < 300; ++i) {
    Imu u(q, Rng(100 + static_cast<std::uint64_t>(i)));
    for (int k = 0; k < static_cast<int>(T * q.rate); ++k) u.measure(Vec3::Zero(), Vec3::Zero());
    var += u.gyro_bias().squaredNorm();
  }
  var /= 900;
  EXPECT_NEAR(var, q.gyro_bias_walk * q.gyro_bias_walk * T,
              0.2 * q.gyro_bias_walk * q.gyro_bias_walk * T);
}

// Small-angle error of the estimate against a level true attitude: 2 (x, y, z) of q.
Vec3 error_angles(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond e = q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q;
  return 2 * e.vec();
}

TEST(Mahony, AtRestTheTiltErrorHasTheOrnsteinUhlenbeckVariance) {
  // Noisier than a BMI088 so the statistic is large against round-off; the analysis only
  // needs kp dt << 1 (here 0.004).
  ImuParams p;
  p.rate = 500;
  p.gyro_noise = 2e-3;
  p.accel_noise = 2e-2;
  Imu imu(p, Rng(5));
  const MahonyGains g{2.0, 0.0};
  MahonyFilter f(g);
  const double dt = 1 / p.rate, T = 4000;
  const int n = static_cast<int>(T * p.rate), burn = static_cast<int>(10 / g.kp * p.rate);
  double s2 = 0;
  int m = 0;
  for (int k = 0; k < n; ++k) {
    f.update(imu.measure(Vec3::Zero(), Vec3(0, 0, kG)), dt);
    if (k < burn) continue;
    const Vec3 e = error_angles(f.attitude());
    s2 += e.x() * e.x() + e.y() * e.y();
    m += 2;
  }
  const double var = s2 / m;
  const double expected =
      (p.gyro_noise * p.gyro_noise + g.kp * g.kp * p.accel_noise * p.accel_noise / (kG * kG)) /
      (2 * g.kp);
  // An OU process of rate kp observed for T: about kp T / 2 independent variances per axis,
  // two axes: relative SE sqrt(2 / (kp T)) = 1.6%; 8% is 5 SE.
  EXPECT_NEAR(var, expected, 0.08 * expected) << var << " vs " << expected;
  std::printf("Mahony tilt error variance %.4g rad^2, analytic %.4g (%.1f%%)\n", var, expected,
              100 * (var / expected - 1));
}

TEST(Mahony, YawHasNoReferenceSoItsErrorWalksWithTheGyroNoise) {
  ImuParams p;
  p.rate = 500;
  p.gyro_noise = 2e-3;
  const double T = 20;
  double s2 = 0;
  const int runs = 300;
  for (int i = 0; i < runs; ++i) {
    Imu imu(p, Rng(1000 + static_cast<std::uint64_t>(i)));
    MahonyFilter f({1.0, 0.0});
    for (int k = 0; k < static_cast<int>(T * p.rate); ++k)
      f.update(imu.measure(Vec3::Zero(), Vec3(0, 0, kG)), 1 / p.rate);
    s2 += std::pow(error_angles(f.attitude()).z(), 2);
  }
  // Variance N^2 T; 300 runs: relative SE sqrt(2 / 300) = 8%; 35% is over 4 SE.
  const double expected = p.gyro_noise * p.gyro_noise * T;
  EXPECT_NEAR(s2 / runs, expected, 0.35 * expected);
}

TEST(Mahony, LearnsAConstantGyroBiasAndOtherwiseTiltsByBiasOverKp) {
  const Vec3 b(0.01, -0.02, 0.0);
  const ImuSample s{b, Vec3(0, 0, kG)};  // at rest, level, no noise
  // Without bias learning the tilt settles where k_p e cancels the bias: |e| = |b| / kp.
  MahonyFilter p_only({1.5, 0.0});
  for (int k = 0; k < 20000; ++k) p_only.update(s, 0.002);
  const Vec3 e = error_angles(p_only.attitude());
  EXPECT_NEAR(std::hypot(e.x(), e.y()), b.norm() / 1.5, 1e-3 * b.norm() / 1.5);
  // With k_i the bias is learnt and the tilt error vanishes.
  MahonyFilter pi({1.5, 0.3});
  for (int k = 0; k < 100000; ++k) pi.update(s, 0.002);
  EXPECT_LT((pi.gyro_bias() - b).norm(), 1e-4 * b.norm());
  EXPECT_LT(error_angles(pi.attitude()).head<2>().norm(), 1e-6);
}

TEST(Mahony, ATiltedStartConvergesAtRateKp) {
  // Start 10 degrees off in roll; with no noise the error decays as exp(-kp t).
  const double kp = 2.0, a0 = 10 * std::numbers::pi / 180;
  MahonyFilter f({kp, 0.0}, Eigen::Quaterniond(Eigen::AngleAxisd(a0, Vec3::UnitX())));
  const ImuSample s{Vec3::Zero(), Vec3(0, 0, kG)};
  for (int k = 0; k < 500; ++k) f.update(s, 0.002);  // 1 s
  const double a = f.attitude().angularDistance(Eigen::Quaterniond::Identity());
  // Exactly: d(theta)/dt = -kp sin(theta); tan(theta/2) = tan(theta0/2) exp(-kp t).
  const double expected = 2 * std::atan(std::tan(a0 / 2) * std::exp(-kp));
  EXPECT_NEAR(a, expected, 0.01 * expected);
}

World quad(std::vector<std::string> sets) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/quadrotor_two_clusters.yaml", sets);
}

TEST(Mahony, TheQuadrotorFliesASearchOnItsEstimate) {
  register_quadrotor_agent();
  const World w = quad({"navigation.attitude=imu", "stop.max_time=120"});
  const TrialResult r = run_trial(w, 2, TrialOptions{.full_logs = true});
  EXPECT_TRUE(r.status == Status::MaxTime || r.status == Status::Completed) << r.failure;
  // Compensated by the (true) velocity's change, the estimate is good to a fraction of a
  // degree; the textbook filter reads the vehicle's own accelerations as tilt.
  EXPECT_GT(r.vehicle.mean_attitude_error, 0.0);
  EXPECT_LT(r.vehicle.mean_attitude_error * 180 / M_PI, 0.5);
  EXPECT_LT(r.vehicle.max_attitude_error * 180 / M_PI, 2.0);
  const TrialResult plain =
      run_trial(quad({"navigation.attitude=imu", "navigation.estimator.compensate=none",
                      "stop.max_time=120"}),
                2, {});
  EXPECT_GT(plain.vehicle.mean_attitude_error, 5 * r.vehicle.mean_attitude_error);
  ASSERT_EQ(r.vehicle_log.size(), r.trajectory.size());
  const auto j = summary_json(w, r);
  EXPECT_NEAR(j["mean_attitude_error_deg"].get<double>(),
              r.vehicle.mean_attitude_error * 180 / M_PI, 1e-12);
  // The logged estimate and error agree with each other at every row.
  for (const auto& s : r.vehicle_log)
    ASSERT_NEAR(s.estimated_q_WB.angularDistance(s.q_WB), s.attitude_error, 1e-9);
  // The same seed flies the same flight; another seed another.
  const TrialResult again = run_trial(w, 2, TrialOptions{.full_logs = true});
  EXPECT_EQ(again.trajectory.back().p, r.trajectory.back().p);
  const TrialResult other = run_trial(w, 3, TrialOptions{.full_logs = true});
  EXPECT_NE(other.trajectory.back().p, r.trajectory.back().p);
  // Ground truth: no error and no attitude columns in the summary.
  const TrialResult truth = run_trial(quad({"stop.max_time=120"}), 2, {});
  EXPECT_EQ(truth.vehicle.mean_attitude_error, 0.0);
  EXPECT_FALSE(summary_json(quad({}), truth).contains("mean_attitude_error_deg"));
  std::printf(
      "IMU flight: mean attitude error %.3f deg, worst %.3f deg, tracking %.3f m vs %.3f m\n",
      r.vehicle.mean_attitude_error * 180 / M_PI, r.vehicle.max_attitude_error * 180 / M_PI,
      r.vehicle.mean_tracking_error, truth.vehicle.mean_tracking_error);
}

TEST(Mahony, BadEstimatorSettingsAreRefusedWithTheirKeys) {
  auto error_of = [](std::vector<std::string> sets) {
    try {
      quad(sets);
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of({"navigation.attitude=compass"}).find("navigation.attitude: must be one of"),
            std::string::npos);
  EXPECT_NE(error_of({"navigation.attitude=imu", "navigation.estimator.kp=0"})
                .find("navigation.estimator.kp: must be > 0"),
            std::string::npos);
  EXPECT_NE(
      error_of({"navigation.attitude=imu", "agent.vehicle={preset: crazyflie, imu: {rate: 300}}"})
          .find("agent.vehicle.imu.rate: must divide agent.physics_rate"),
      std::string::npos);
  EXPECT_NE(error_of({"agent.type=kinematic", "navigation.attitude=imu"})
                .find("navigation.attitude: imu needs agent.type quadrotor"),
            std::string::npos);
  EXPECT_NE(error_of({"agent.vehicle={preset: crazyflie, imu: {gyro_nois: 1}}"}).find("gyro_noise"),
            std::string::npos);
  // A gain the filter's step cannot follow, and a vehicle without an IMU of its own.
  EXPECT_NE(error_of({"navigation.attitude=imu", "navigation.estimator.kp=5000"})
                .find("navigation.estimator.kp: 5000 is too large for a 500 Hz IMU"),
            std::string::npos);
  EXPECT_NE(error_of({"navigation.attitude=imu", "agent.vehicle={preset: crazyflie, imu: none}"})
                .find("navigation.attitude: imu, but the vehicle 'crazyflie' has no IMU"),
            std::string::npos);
  EXPECT_NE(error_of({"navigation.attitude=imu",
                      "agent.vehicle={preset: crazyflie, imu: {gyro_noise: .inf}}"})
                .find("agent.vehicle.imu.gyro_noise: must be a finite"),
            std::string::npos);
}

}  // namespace
}  // namespace levysim
